#pragma once
// The flow's force on the wall particles that report it ([[wall_box]]es with report_force, and
// the walls a structure carries): minus the pair terms of the momentum pass (sph/momentum.hpp:
// pressure, artificial and Morris viscosity), gathered per wall over its fluid neighbours with
// the fluid particle's factors, so that a structure takes exactly what the fluid felt (Newton's
// third law pair by pair).
#include <string>
#include <vector>

#include "sph/neighbour_grid.hpp"
#include "sph/particle_arrays.hpp"
#include "sph/rate_terms.hpp"

namespace sphfdem {

// Walls whose ids lie in [id_begin, id_end) report the flow's force on them.
struct WallGroup {
  std::string name;
  std::int64_t id_begin = 0, id_end = 0;
  Vec3 force = Vec3::Zero();
};

// The group holding a wall's id, or -1.
int wall_group_of(const std::vector<WallGroup>& groups, std::int64_t id);

// force: 3 per wall particle (index - fluid) [N]; group: per wall particle, its group or -1.
// The groups' totals are summed serially in index order: the same on any thread count.
template <class K>
void wall_reactions(const ParticleArrays& P, const NeighbourGrid& fluid_grid,
                    const K& kernel, const RateTerms& terms, const RateWork& work, std::vector<WallGroup>& groups,
                    std::vector<double>& force, std::vector<int>& group);

}  // namespace sphfdem
