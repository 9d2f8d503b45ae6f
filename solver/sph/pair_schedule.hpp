#pragma once
// The order in which a pass that visits each particle pair once (Newton's third law: the pair's
// terms are computed once and applied to both particles) walks its particles, so that threads
// never write the same particle at once and every sum comes out the same on any thread count.
//
// The particles of a built NeighbourGrid are cut into slabs along one axis, each at least two
// cells (one kernel support) thick, so that a particle's neighbours lie in its own slab or the
// next one on either side. Slabs are coloured 0, 1, 2 in turn; the slabs of one colour write no
// particle in common and run in parallel, one colour after the other, the largest slabs of a
// colour handed out first (the order within a colour changes no sum). Within a slab the
// particles run in the grid's sorted order. The slabs, their colours and the order inside them
// depend on the particles' positions only, never on the threads: a particle's sum is built in
// one fixed order (DESIGN.md §4), while the threads take whole slabs as they come free.
//
// The axis is the one along which the particles span the most cells (the dam break's water
// spreads along x into a layer a few cells deep: slabs along z would leave one thread idle), and
// there are up to 48 slabs, 16 a colour, so that two threads stay balanced within a few percent.
#include <array>
#include <cstdint>
#include <vector>

#ifdef _OPENMP
#include <omp.h>
#endif

#include "sph/neighbour_grid.hpp"

namespace sphfdem {

class PairSchedule {
 public:
  static constexpr int max_slabs = 48;
  // Slabs run as tasks (see run) from this many particles a slab on average.
  static constexpr std::size_t task_particles = 256;
  // From the grid's last build (over n particles).
  void build(const NeighbourGrid& grid, std::size_t n);

  // Calls owner(s, slab) for every sorted position s of the grid, slab by slab as above. slab
  // indexes per-slab accumulators (0..slabs()-1): reductions across owners go through them, in
  // slab order, so that they too are the same on any thread count.
  //
  // The phases are not run with a barrier between them: each slab is a task that waits only for
  // the slabs that write the particles it writes (those within two of it), and of those, for the
  // ones of earlier phases. Every particle then takes its slabs' terms in the phases' order, as
  // with a barrier, bit for bit, while a thread that would have waited at the end of a phase
  // starts on the next one (the barriers cost 7.5 % of a 2-thread step at 128k particles).
  template <class F>
  void run(F&& owner) const {
    const int ns = static_cast<int>(slabs());
    const auto run_slab = [&](int slab) {
      for (std::uint32_t q = slab_start_[slab]; q < slab_start_[slab + 1]; ++q) owner(order_[q], slab);
    };
#ifdef _OPENMP
    // A task costs a few microseconds: with a few particles a slab (a small flow stepped many
    // times: the G62 hydrograph's first seconds ran 13 % slower as tasks) the phases run as
    // parallel loops with a barrier between them instead. Both orders give the same bits.
    const bool tasks = ns >= 4 && omp_get_max_threads() > 1 && order_.size() >= task_particles * static_cast<std::size_t>(ns);
    if (!tasks && omp_get_max_threads() > 1) {
      for (const std::vector<int>& phase : phases_) {
        const long count = static_cast<long>(phase.size());
#pragma omp parallel for schedule(dynamic, 1)
        for (long k = 0; k < count; ++k) run_slab(phase[static_cast<std::size_t>(k)]);
      }
      return;
    }
    if (tasks) {
      // region[k + 1] stands for slab k's particles; a slab writes its own and its two
      // neighbours' (region[0] and region[ns + 1]: beyond the ends of an open axis, no slab's).
      [[maybe_unused]] char region[max_slabs + 2];  // only its addresses are used
#pragma omp parallel
#pragma omp single
      for (const std::vector<int>& phase : phases_) {
        for (const int slab : phase) {
          const int left = ring_ ? (slab + ns - 1) % ns + 1 : slab;
          const int right = ring_ ? (slab + 1) % ns + 1 : slab + 2;
#pragma omp task firstprivate(slab) depend(inout : region[left], region[slab + 1], region[right])
          run_slab(slab);
        }
      }
      return;
    }
#endif
    for (const std::vector<int>& phase : phases_)
      for (const int slab : phase) run_slab(slab);
  }

  std::size_t slabs() const { return slab_start_.empty() ? 0 : slab_start_.size() - 1; }  // <= max_slabs
  int axis() const { return axis_; }
  const std::vector<std::vector<int>>& phases() const { return phases_; }

 private:
  int axis_ = 0;
  bool ring_ = false;  // the slabs tile a periodic axis: the last meets the first
  std::vector<std::uint32_t> order_;       // sorted positions, slab by slab
  std::vector<std::uint32_t> slab_start_;  // slab s is order_[slab_start_[s], slab_start_[s + 1])
  std::vector<std::vector<int>> phases_;   // the slabs run together, one phase after the other
  std::vector<int> coord_;                 // scratch: each position's slab
  std::vector<int> cells_;                 // scratch: each position's cell, three coordinates
};

// The grids of a pair-once pass: each fluid pair is visited once, from the particle that sorts
// first in `fluid` (built over the fluid), in the order of `schedule` (built from `fluid`); each
// fluid particle's wall neighbours come from `walls` (built over the walls alone, indices counted
// from the first wall), or there are none (null).
struct PairGrids {
  const NeighbourGrid& fluid;
  const NeighbourGrid* walls;
  const PairSchedule& schedule;
};

}  // namespace sphfdem
