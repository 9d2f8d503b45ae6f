# The solver library: everything but the CLI. Physics modules and I/O, no verification code.

# CGAL is confined to one translation unit (slow to compile; its -frounding-math must not
# reach the physics kernels), built as an object library and folded into the solver.
add_library(sphfdem_cgal OBJECT geometry/voronoi_blocks.cpp)
target_include_directories(sphfdem_cgal PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_options(sphfdem_cgal PRIVATE ${SPHFDEM_WARNINGS})
target_link_libraries(sphfdem_cgal PRIVATE CGAL::CGAL Eigen3::Eigen GSL::gsl)

add_library(sphfdem_solver
  core/error.cpp
  core/state_hash.cpp
  core/state_archive.cpp
  core/fixed_order_sum.cpp
  core/random.cpp
  core/threads.cpp
  core/cpu_features.cpp
  core/progress.cpp
  ${SPHFDEM_BUILD_INFO_CPP}
  scene/parameter.cpp
  scene/scene.cpp
  scene/scene_reader.cpp
  sph/eos_us_up.cpp
  sph/eos_tait.cpp
  sph/fluid_eos.cpp
  sph/rheology.cpp
  sph/flow_material.cpp
  sph/viscoplastic_flow.cpp
  sph/neighbour_grid.cpp
  sph/candidate_filter_avx512.cpp
  sph/pair_scalars.cpp
  sph/pair_scalars_avx512.cpp
  sph/inflow.cpp
  sph/laplacian_correction.cpp
  sph/drucker_prager.cpp
  sph/granular_flow.cpp
  sph/implicit_viscosity.cpp
  sph/particle_arrays.cpp
  sph/particle_eos.cpp
  sph/wall_extrapolation.cpp
  sph/velocity_gradient.cpp
  sph/pair_schedule.cpp
  sph/momentum.cpp
  sph/wall_reactions.cpp
  sph/wall_friction.cpp
  sph/sph_system.cpp
  fdem/spring_mass.cpp
  fdem/lumped_bar.cpp
  fdem/cohesive_law.cpp
  fdem/corotational_tetrahedron.cpp
  geometry/block_mesh.cpp
  fdem/fdem_system.cpp
  contact/block_contact.cpp
  geometry/gmsh_reader.cpp
  geometry/triangle_mesh.cpp
  geometry/box_bins.cpp
  geometry/height_field.cpp
  contact/particle_surface.cpp
  time/central_difference.cpp
  $<TARGET_OBJECTS:sphfdem_cgal>
  io/atomic_file.cpp
  io/csv_series.cpp
  io/hdf5_snapshot.cpp
  io/checkpoint.cpp
  io/json_file.cpp
  io/dem_raster.cpp
  model/model.cpp
  model/run_loop.cpp
  model/checkpointing.cpp
  model/sph_setup.cpp
  model/coupled_stepper.cpp
  model/series_observers.cpp
  model/sph_run.cpp
  model/runout_maps.cpp
  model/structure_boundary.cpp
)
add_dependencies(sphfdem_solver sphfdem_build_info)
# The vector candidate filter, chosen at run time where the CPU has AVX-512 (the rest of the
# build targets plain x86-64): no contraction into fused multiply-adds, so that its separations
# and r^2 are the scalar loop's bits (sph/candidate_filter.hpp).
set_source_files_properties(sph/candidate_filter_avx512.cpp PROPERTIES
  COMPILE_OPTIONS "-mavx512f;-mavx512vl;-ffp-contract=off")
# The pair scalars' loop, compiled twice (sph/pair_scalars.hpp): both without contraction, so
# that the two forms agree bit for bit on any build, and without errno from the square root
# (which changes no value: r^2 >= 0), whose branch kept the loop from vectorising.
set_source_files_properties(sph/pair_scalars_avx512.cpp PROPERTIES
  COMPILE_OPTIONS "-mavx512f;-mavx512vl;-ffp-contract=off;-fno-math-errno")
set_source_files_properties(sph/pair_scalars.cpp PROPERTIES
  COMPILE_OPTIONS "-ffp-contract=off;-fno-math-errno")
target_include_directories(sphfdem_solver PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_include_directories(sphfdem_solver SYSTEM PRIVATE ${HDF5_INCLUDE_DIRS})
target_compile_options(sphfdem_solver PRIVATE ${SPHFDEM_WARNINGS})
target_link_libraries(sphfdem_solver
  PUBLIC Eigen3::Eigen nlohmann_json::nlohmann_json OpenMP::OpenMP_CXX GSL::gsl
  PRIVATE tomlplusplus::tomlplusplus ${HDF5_C_LIBRARIES} $<LINK_ONLY:CGAL::CGAL> GDAL::GDAL)

add_executable(sphfdem app/main.cpp)
target_compile_options(sphfdem PRIVATE ${SPHFDEM_WARNINGS})
target_compile_definitions(sphfdem PRIVATE SPHFDEM_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
target_link_libraries(sphfdem PRIVATE sphfdem_verification sphfdem_solver CLI11::CLI11)
