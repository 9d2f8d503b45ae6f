#include "sph/pair_schedule.hpp"

#include "core/threads.hpp"

#include <algorithm>
#include <climits>

namespace sphfdem {

void PairSchedule::build(const NeighbourGrid& grid, std::size_t n) {
  const std::vector<std::uint32_t>& sorted = grid.sorted();
  // Each position's cell (its three coordinates, kept for the slabs below) and their extent, in
  // parallel: a serial build was 1.5 % of a 2-thread step at 128k fluid particles.
  int lo[3] = {INT_MAX, INT_MAX, INT_MAX}, hi[3] = {INT_MIN, INT_MIN, INT_MIN};
  cells_.resize(3 * n);
  const long nl = static_cast<long>(n);
#pragma omp parallel for schedule(static) reduction(min : lo[:3]) reduction(max : hi[:3]) if (nl > parallel_loop_min)
  for (long s = 0; s < nl; ++s) {
    const auto c = grid.cell_of(sorted[s]);
    for (int a = 0; a < 3; ++a) {
      cells_[3 * s + a] = c[a];
      lo[a] = std::min(lo[a], c[a]), hi[a] = std::max(hi[a], c[a]);
    }
  }
  // The axis the particles span most cells along (the first of equals).
  axis_ = 0;
  for (int a = 1; a < 3; ++a)
    if (n > 0 && hi[a] - lo[a] > hi[axis_] - lo[axis_]) axis_ = a;
  const bool ring = grid.periodic(axis_);
  ring_ = ring;
  // On a periodic axis the slabs tile the whole ring (the last meets the first); otherwise the
  // particles' span.
  const int first = ring ? 0 : (n > 0 ? lo[axis_] : 0);
  const int layers = ring ? grid.cells()[axis_] : (n > 0 ? hi[axis_] - lo[axis_] + 1 : 1);
  const int width = std::max(NeighbourGrid::reach, (layers + max_slabs - 1) / max_slabs);
  // Every slab at least `width` cells thick: the remainder goes to the last one.
  const int slabs = std::max(1, layers / width);
  coord_.resize(n);
  slab_start_.assign(static_cast<std::size_t>(slabs) + 1, 0);
  for (std::size_t s = 0; s < n; ++s) {
    const int slab = std::min(slabs - 1, (cells_[3 * s + static_cast<std::size_t>(axis_)] - first) / width);
    coord_[s] = slab;
    ++slab_start_[static_cast<std::size_t>(slab) + 1];
  }
  for (int k = 0; k < slabs; ++k) slab_start_[k + 1] += slab_start_[k];
  order_.resize(n);
  {
    std::vector<std::uint32_t> fill(slab_start_.begin(), slab_start_.end() - 1);
    for (std::size_t s = 0; s < n; ++s) order_[fill[coord_[s]]++] = static_cast<std::uint32_t>(s);
  }
  // Colours 0, 1, 2 in turn: slabs of one colour are three apart, and the slabs between two of
  // them, which both may write, lie apart as well. On a ring the count must then be a multiple
  // of 3 for the last to meet the first in the same pattern: the one or two slabs beyond that
  // each run alone after the others.
  phases_.assign(3, {});
  const int coloured = ring ? slabs - slabs % 3 : slabs;
  for (int k = 0; k < coloured; ++k) phases_[k % 3].push_back(k);
  for (int k = coloured; k < slabs; ++k) phases_.push_back({k});
  std::erase_if(phases_, [](const std::vector<int>& p) { return p.empty(); });
  // Within a phase the slabs write no particle in common, so the order they are handed out in
  // changes no sum: the largest go first, and the small ones fill the gaps at the end of the
  // phase, when a thread would otherwise wait for the other's last large slab.
  for (std::vector<int>& phase : phases_)
    std::stable_sort(phase.begin(), phase.end(), [&](int a, int b) {
      return slab_start_[a + 1] - slab_start_[a] > slab_start_[b + 1] - slab_start_[b];
    });
}

}  // namespace sphfdem
