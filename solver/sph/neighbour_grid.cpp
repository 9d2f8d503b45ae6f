#include "sph/neighbour_grid.hpp"

#include <algorithm>
#include <cmath>

#include "core/error.hpp"

namespace sphfdem {

namespace {
constexpr std::size_t max_cells = 1u << 27;  // 134M cells: a guard against a mistyped domain
}

NeighbourGrid::NeighbourGrid(const Real3& min, const Real3& max, const Bool3& periodic, double support)
    : min_(min), periodic_(periodic), support2_(support * support) {
  std::size_t total = 1;
  for (int a = 0; a < 3; ++a) {
    length_[a] = max[a] - min[a];
    SPHFDEM_VERIFY(length_[a] > 0.0, "grid axis " << a << " has no length");
    // Cells no smaller than support/reach; a periodic axis must hold a whole number of cells,
    // and more than the stencil's width so that no neighbour is visited twice.
    n_[a] = std::max(1, static_cast<int>(std::floor(length_[a] * reach / support)));
    if (periodic_[a]) {
      SPHFDEM_REQUIRE(input, n_[a] >= 2 * reach + 1,
                      "a periodic axis needs at least 3 kernel supports of length; axis " << a << " has "
                                                                                             << length_[a] << " m");
    }
    size_[a] = length_[a] / n_[a];
    inv_size_[a] = 1.0 / size_[a];
    total *= static_cast<std::size_t>(n_[a]);
  }
  SPHFDEM_REQUIRE(input, total <= max_cells,
                  "the neighbour grid would need " << total << " cells; the [domain] is far larger than the particles need");
  cell_start_.assign(total + 1, 0);
}

void NeighbourGrid::build(const double* x, const double* y, const double* z, std::size_t n, std::size_t n_marked) {
  cell_of_.resize(n);
  sorted_.resize(n);
  std::fill(cell_start_.begin(), cell_start_.end(), 0u);
  marked_.assign(cell_start_.size() - 1, 0u);
  for (std::size_t p = 0; p < n; ++p) {
    const std::size_t c = (static_cast<std::size_t>(cell_coord(z[p], 2)) * n_[1] + cell_coord(y[p], 1)) * n_[0] +
                          cell_coord(x[p], 0);
    cell_of_[p] = static_cast<std::uint32_t>(c);
    ++cell_start_[c + 1];
    if (p < n_marked) ++marked_[c];
  }
  for (std::size_t c = 1; c < cell_start_.size(); ++c) cell_start_[c] += cell_start_[c - 1];
  fill_.assign(cell_start_.begin(), cell_start_.end() - 1);
  for (std::size_t p = 0; p < n; ++p) sorted_[fill_[cell_of_[p]]++] = static_cast<std::uint32_t>(p);
}

}  // namespace sphfdem
