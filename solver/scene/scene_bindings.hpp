#pragma once
// The bindings of each scene section (internal to scene/).
#include "scene/parameter.hpp"
#include "scene/scene.hpp"

namespace sphfdem {
const SectionBinding<RunParams>& run_binding();
const SectionBinding<OutputParams>& output_binding();
const SectionBinding<SpringMassParams>& spring_mass_binding();
const SectionBinding<BarParams>& bar_binding();
const SectionBinding<MaterialParams>& material_binding();
const SectionBinding<SphParams>& sph_binding();
const SectionBinding<DomainParams>& domain_binding();
const SectionBinding<BoxParams>& fluid_box_binding();
const SectionBinding<BoxParams>& wall_box_binding();
const SectionBinding<StructureParams>& structure_binding();
const SectionBinding<SurfaceParams>& surface_binding();
const SectionBinding<TerrainParams>& terrain_binding();
const SectionBinding<CohesiveParams>& cohesive_binding();
const SectionBinding<InflowParams>& inflow_binding();
}  // namespace sphfdem
