#pragma once
// What an SphSystem is built from: plain data, made by the set-up stage (model/sph_setup.hpp)
// from a scene and the files it names. solver/sph reads no scene and no file.
#include <cstddef>
#include <vector>

#include "contact/particle_surface.hpp"
#include "sph/flow_params.hpp"
#include "sph/inflow.hpp"
#include "sph/particle_arrays.hpp"
#include "sph/wall_friction.hpp"
#include "sph/wall_reactions.hpp"

namespace sphfdem {

struct SphSetup {
  SphParams sph;
  MaterialParams material;
  DomainParams domain;
  ParticleArrays particles;             // fluid then walls; ids 0..size-1 in this order
  std::vector<WallGroup> wall_groups;   // walls that report the flow's force (id ranges)
  std::vector<CoulombWallGroup> coulomb_walls;  // walls a soil slides on with Coulomb friction (id ranges)
  // Wall boxes at rest until a start time, then at their velocity (id ranges).
  struct DelayedWalls {
    std::int64_t id_begin = 0, id_end = 0;
    Real3 velocity{};
    double start_time = 0.0;  // [s]
  };
  std::vector<DelayedWalls> delayed_walls;
  // [sph] hydrostatic_start with a soil: each fluid particle's depth below its box's top along
  // the body force [m] (SphSystem sets the geostatic stress from it); empty otherwise.
  std::vector<double> geostatic_depth;
  std::vector<ContactSurface> surfaces; // rigid contact surfaces, meshes read (Eq. 8-9)
  std::vector<InflowSource> inflows;    // hydrographs read
  std::size_t capacity = 0;             // particles to make room for: the inflows' releases to the end
};

}  // namespace sphfdem
