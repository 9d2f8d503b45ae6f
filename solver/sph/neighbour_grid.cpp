#include "sph/neighbour_grid.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>

#include "core/cpu_features.hpp"
#include "core/error.hpp"
#include "core/threads.hpp"

namespace sphfdem {

bool candidate_filter_vector_available() { return cpu_has_avx512(); }

namespace {
// Up to 8M cells (64 MB of per-cell arrays) the grid is dense: clearing it each step costs less
// than the sort of the sparse form. Beyond, sparse, up to 2^42 cells (a guard against a mistyped
// domain: a linear index must fit the radix sort's 44 bits).
constexpr std::size_t dense_cells = std::size_t{1} << 23;
constexpr std::size_t max_cells = std::size_t{1} << 42;
constexpr int radix_bits = 11, radix_passes = 4;  // 44 bits
// A build's element-wise loops (each particle's cell, each cell's occupancy, the sorted copies)
// run in parallel from core/threads.hpp's size.
constexpr long parallel_from = parallel_loop_min;
}  // namespace

NeighbourGrid::NeighbourGrid(const Real3& min, const Real3& max, const Bool3& periodic, double support,
                             Form form)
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
  sparse_ = form == Form::sparse || (form == Form::automatic && total > dense_cells);
  if (!sparse_) cell_start_.assign(total + 1, 0);
  closed_dense_ = !sparse_ && !periodic_[0] && !periodic_[1] && !periodic_[2];
  vector_ = candidate_filter_vector_available();
}

void NeighbourGrid::copy_sorted_positions(const double* x, const double* y, const double* z) {
  ++builds_;
  const bool copy = vector_;
  built_[0] = copy ? x : nullptr, built_[1] = copy ? y : nullptr, built_[2] = copy ? z : nullptr;
  if (!copy) return;
  const long n = static_cast<long>(sorted_.size());
  xs_.resize(sorted_.size()), ys_.resize(sorted_.size()), zs_.resize(sorted_.size());
#pragma omp parallel for schedule(static) if (n > parallel_from)
  for (long s = 0; s < n; ++s) {
    const std::uint32_t p = sorted_[s];
    xs_[s] = x[p], ys_[s] = y[p], zs_[s] = z[p];
  }
}

bool NeighbourGrid::build_if_moved(const double* x, const double* y, const double* z, std::size_t n) {
  // memcmp, not ==: -0.0 and 0.0 (which a build might sort alike) count as moved, so that the
  // test is the build's own input, bit for bit.
  const std::size_t bytes = n * sizeof(double);
  if (kept_ && n == kept_x_.size() && x == kept_from_[0] && y == kept_from_[1] && z == kept_from_[2] &&
      (n == 0 || (std::memcmp(x, kept_x_.data(), bytes) == 0 && std::memcmp(y, kept_y_.data(), bytes) == 0 &&
                  std::memcmp(z, kept_z_.data(), bytes) == 0)))
    return false;
  build(x, y, z, n);
  kept_x_.assign(x, x + n), kept_y_.assign(y, y + n), kept_z_.assign(z, z + n);
  kept_from_[0] = x, kept_from_[1] = y, kept_from_[2] = z;
  kept_ = true;
  return true;
}

void NeighbourGrid::build(const double* x, const double* y, const double* z, std::size_t n, std::size_t n_marked) {
  kept_ = false;
  if (sparse_) return build_sparse(x, y, z, n, n_marked);
  cell_of_.resize(n);
  sorted_.resize(n);
  std::fill(cell_start_.begin(), cell_start_.end(), 0u);
  // The cells in parallel (each particle's own); the counts and the sort stay serial, in index
  // order, so that a cell's particles keep their order.
  const long nl = static_cast<long>(n);
#pragma omp parallel for schedule(static) if (nl > parallel_from)
  for (long p = 0; p < nl; ++p)
    cell_of_[p] = static_cast<std::uint32_t>(
        (static_cast<std::size_t>(cell_coord(z[p], 2)) * n_[1] + cell_coord(y[p], 1)) * n_[0] + cell_coord(x[p], 0));
  for (std::size_t p = 0; p < n; ++p) ++cell_start_[cell_of_[p] + 1];
  for (std::size_t c = 1; c < cell_start_.size(); ++c) cell_start_[c] += cell_start_[c - 1];
  fill_.assign(cell_start_.begin(), cell_start_.end() - 1);
  for (std::size_t p = 0; p < n; ++p) sorted_[fill_[cell_of_[p]]++] = static_cast<std::uint32_t>(p);
  build_near(n);
  mark_first(n_marked);
  copy_sorted_positions(x, y, z);
}

void NeighbourGrid::mark_first(std::size_t n_marked) {
  if (n_marked == 0) {
    mark_prefix_.clear();
    return;
  }
  fill_marks([&](std::uint32_t p) { return p < n_marked; });
}

void NeighbourGrid::build_sparse(const double* x, const double* y, const double* z, std::size_t n,
                                std::size_t n_marked) {
  key_.resize(n);
  const long nl = static_cast<long>(n);
#pragma omp parallel for schedule(static) if (nl > parallel_from)
  for (long p = 0; p < nl; ++p)
    key_[p] = (static_cast<std::uint64_t>(cell_coord(z[p], 2)) * n_[1] + cell_coord(y[p], 1)) * n_[0] +
              cell_coord(x[p], 0);
  // LSD radix sort of the indices by key: stable, so a cell's particles stay in index order,
  // the counting sort's order of the dense form.
  sorted_.resize(n);
  radix_index_.resize(n);
  for (std::size_t p = 0; p < n; ++p) sorted_[p] = static_cast<std::uint32_t>(p);
  std::array<std::uint32_t, (1u << radix_bits) + 1> count{};
  for (int pass = 0; pass < radix_passes; ++pass) {
    const int shift = pass * radix_bits;
    const std::uint64_t mask = (std::uint64_t{1} << radix_bits) - 1;
    count.fill(0);
    for (std::size_t p = 0; p < n; ++p) ++count[((key_[sorted_[p]] >> shift) & mask) + 1];
    if (count[1] == n) continue;  // every key has this digit 0: the order stands
    for (std::size_t d = 1; d < count.size(); ++d) count[d] += count[d - 1];
    for (std::size_t p = 0; p < n; ++p) radix_index_[count[(key_[sorted_[p]] >> shift) & mask]++] = sorted_[p];
    sorted_.swap(radix_index_);
  }
  sorted_key_.resize(n);
  for (std::size_t s = 0; s < n; ++s) sorted_key_[s] = key_[sorted_[s]];
  // The occupied rows along x (runs of equal key / n_x in the sorted keys) into the row table.
  const std::uint64_t nx = static_cast<std::uint64_t>(n_[0]);
  std::size_t rows = 0;
  for (std::size_t s = 0; s < n; ++s) rows += s == 0 || sorted_key_[s] / nx != sorted_key_[s - 1] / nx ? 1 : 0;
  int bits = 4;
  while ((std::size_t{1} << bits) < 2 * rows) ++bits;
  row_table_.assign(std::size_t{1} << bits, RowRun{empty_row, 0, 0});
  row_mask_ = (std::size_t{1} << bits) - 1;
  row_shift_ = 64 - bits;
  for (std::size_t s = 0; s < n;) {
    const std::uint64_t row = sorted_key_[s] / nx;
    std::size_t e = s + 1;
    while (e < n && sorted_key_[e] / nx == row) ++e;
    std::size_t slot = row_slot(row);
    while (row_table_[slot].row != empty_row) slot = (slot + 1) & row_mask_;
    row_table_[slot] = {row, static_cast<std::uint32_t>(s), static_cast<std::uint32_t>(e)};
    s = e;
  }
  mark_first(n_marked);
  copy_sorted_positions(x, y, z);
}

void NeighbourGrid::remark(const std::uint8_t* mark) {
  fill_marks([&](std::uint32_t p) { return mark[p] != 0; });
}

void NeighbourGrid::build_near(std::size_t n) {
  const std::size_t total = cell_start_.size() - 1;
  // Worth it where the cells are not many more than the particles: three passes over the cells
  // against a stencil scan per question (a small flow in a large tank asks the scan instead).
  if (total > 8 * std::max<std::size_t>(n, 1024)) {
    near_.clear();
    return;
  }
  near_.resize(total);
  near_scratch_.resize(total);
  const long cells = static_cast<long>(total);
#pragma omp parallel for schedule(static) if (cells > parallel_from)
  for (long c = 0; c < cells; ++c) near_scratch_[c] = cell_start_[c + 1] != cell_start_[c] ? 1 : 0;
  // Dilate by the stencil's reach along x, then y, then z (a cell is near when any cell of its
  // 5 x 5 x 5 stencil is occupied; periodic axes wrap, closed sides cut, as the stencil does).
  // Along an axis, a run of cells `len` long with stride `st` between neighbours, and `inner`
  // consecutive cells that move together (whole rows along y, whole planes along z).
  const std::size_t nx = static_cast<std::size_t>(n_[0]), ny = static_cast<std::size_t>(n_[1]),
                    nz = static_cast<std::size_t>(n_[2]);
  std::uint8_t* from = near_scratch_.data();
  std::uint8_t* to = near_.data();
  // Each output run of `inner` cells is written from the input alone: the runs of a pass go in
  // parallel, over the outer index where there is more than one, else over the runs along the axis.
  const auto dilate = [&](int axis, std::size_t outer, std::size_t len, std::size_t inner) {
    // By value: a byte store may alias whatever is reached through a reference, which keeps
    // the compiler from holding such a value in a register across the stores.
    const bool wraps = periodic_[axis];
    const std::uint8_t* const source = from;
    std::uint8_t* const target = to;
    // The run d cells from run i along the axis: wrapped on a periodic axis, -1 beyond a closed side.
    const auto neighbour_run = [wraps, len](std::size_t i, int d) {
      long k = static_cast<long>(i) + d;
      if (k >= 0 && k < static_cast<long>(len)) return k;
      if (!wraps) return -1L;
      return k < 0 ? k + static_cast<long>(len) : k - static_cast<long>(len);
    };
    const auto dilate_run = [source, target, len, inner, neighbour_run](std::size_t o, std::size_t i) {
      const std::uint8_t* src = source + o * len * inner;
      std::uint8_t* out = target + (o * len + i) * inner;
      if (inner == 1) {
        // Along x, cell by cell: the general loop's set-up per byte made this pass five times
        // slower than the OR of five bytes it is.
        std::uint8_t v = 0;
        for (int d = -reach; d <= reach; ++d)
          if (const long k = neighbour_run(i, d); k >= 0) v |= src[k];
        *out = v;
        return;
      }
      std::fill(out, out + inner, std::uint8_t{0});
      for (int d = -reach; d <= reach; ++d) {
        const long k = neighbour_run(i, d);
        if (k < 0) continue;
        const std::uint8_t* in = src + static_cast<std::size_t>(k) * inner;
        const std::size_t count = inner;
        for (std::size_t t = 0; t < count; ++t) out[t] |= in[t];
      }
    };
    if (outer > 1) {
      const long no = static_cast<long>(outer);
#pragma omp parallel for schedule(static) if (static_cast<long>(total) > parallel_from)
      for (long o = 0; o < no; ++o)
        for (std::size_t i = 0; i < len; ++i) dilate_run(static_cast<std::size_t>(o), i);
    } else {
      const long nl = static_cast<long>(len);
#pragma omp parallel for schedule(static) if (static_cast<long>(total) > parallel_from)
      for (long i = 0; i < nl; ++i) dilate_run(0, static_cast<std::size_t>(i));
    }
    std::swap(from, to);
  };
  dilate(0, ny * nz, nx, 1);
  dilate(1, nz, ny, nx);
  dilate(2, 1, nz, nx * ny);
  if (from != near_.data()) std::copy(from, from + total, near_.data());
}

bool NeighbourGrid::occupied_near(double px, double py, double pz) const {
  if (!near_.empty()) return near_at(px, py, pz) != 0;
  return any_segment(px, py, pz, [](std::uint32_t b, std::uint32_t e) { return b != e; });
}

bool NeighbourGrid::marked_near(double px, double py, double pz) const {
  if (mark_prefix_.empty()) return false;  // none marked
  return any_segment(px, py, pz, [&](std::uint32_t b, std::uint32_t e) { return mark_prefix_[e] != mark_prefix_[b]; });
}

}  // namespace sphfdem
