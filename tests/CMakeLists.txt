include(GoogleTest)

# --- unit: GoogleTest, one file per solver module ------------------------------------------
add_executable(sphfdem_unit_tests
  test_core.cpp
  test_scene_reader.cpp
  test_eos_us_up.cpp
  test_central_difference.cpp
  test_io.cpp
  test_harness.cpp
  test_sph.cpp
  test_pair_scalars.cpp
  test_inflow.cpp
  test_fdem.cpp
  test_geometry.cpp
  test_coupling.cpp
  test_terrain.cpp
  test_granular.cpp
  test_stress_diffusion.cpp
  test_sleeping_deposits.cpp
  test_wall_friction.cpp
  test_checkpoint.cpp
)
target_compile_options(sphfdem_unit_tests PRIVATE ${SPHFDEM_WARNINGS})
target_compile_definitions(sphfdem_unit_tests PRIVATE SPHFDEM_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
target_link_libraries(sphfdem_unit_tests PRIVATE sphfdem_verification sphfdem_solver GTest::gtest_main GDAL::GDAL)
# ctest runs two tests at once: threads that wait passively keep two threaded tests sharing two
# cores from spinning against each other (two 4 s SPH tests took minutes side by side in CI).
gtest_discover_tests(sphfdem_unit_tests PROPERTIES LABELS unit ENVIRONMENT "OMP_WAIT_POLICY=PASSIVE"
                     DISCOVERY_TIMEOUT 60)

# Thread-count determinism runs alone: two threaded processes on two cores time-slice each
# other's parallel regions and crawl (the results would still agree, but slowly).
add_executable(sphfdem_determinism_tests test_determinism.cpp)
target_compile_options(sphfdem_determinism_tests PRIVATE ${SPHFDEM_WARNINGS})
target_compile_definitions(sphfdem_determinism_tests PRIVATE SPHFDEM_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
target_link_libraries(sphfdem_determinism_tests PRIVATE sphfdem_solver GTest::gtest_main)
gtest_discover_tests(sphfdem_determinism_tests PROPERTIES LABELS "unit;regression" RUN_SERIAL TRUE DISCOVERY_TIMEOUT 60)

set(SPHFDEM_BIN $<TARGET_FILE:sphfdem>)
set(CLI_SCRIPT ${CMAKE_CURRENT_SOURCE_DIR}/cli/expect_exit.cmake)
set(CLI_OUT ${CMAKE_BINARY_DIR}/cli-tests)

# --- unit: the command line's contracts (DESIGN.md §5) --------------------------------------
add_test(NAME cli_bad_key_exit_2
  COMMAND ${CMAKE_COMMAND} "-DCOMMAND=${SPHFDEM_BIN};run;${CMAKE_CURRENT_SOURCE_DIR}/data/bad_unknown_key.toml;--out;${CLI_OUT}/bad_key"
          -DEXIT=2 "-DCONTAINS=bad_unknown_key.toml:9:;elemnts;did you mean \"elements\"" "-DABSENT=${CLI_OUT}/bad_key"
          "-DCLEAN=${CLI_OUT}/bad_key" -P ${CLI_SCRIPT})
add_test(NAME cli_bad_range_exit_2
  COMMAND ${CMAKE_COMMAND} "-DCOMMAND=${SPHFDEM_BIN};run;${CMAKE_CURRENT_SOURCE_DIR}/data/bad_range.toml;--out;${CLI_OUT}/bad_range"
          -DEXIT=2 "-DCONTAINS=bad_range.toml:7:;stiffness = -5;out of range;> 0" "-DABSENT=${CLI_OUT}/bad_range"
          "-DCLEAN=${CLI_OUT}/bad_range" -P ${CLI_SCRIPT})
# Two sections with one name, and a sound speed whose stable step cannot advance a run: refused
# before any work (issue 14).
add_test(NAME cli_duplicate_name_exit_2
  COMMAND ${CMAKE_COMMAND} "-DCOMMAND=${SPHFDEM_BIN};run;${CMAKE_CURRENT_SOURCE_DIR}/data/bad_duplicate_name.toml;--out;${CLI_OUT}/dup"
          -DEXIT=2 "-DCONTAINS=bad_duplicate_name.toml:25:;[[wall_box]] #1 name = \"channel\";[[fluid_box]] #1 (;bad_duplicate_name.toml:20)"
          "-DABSENT=${CLI_OUT}/dup" "-DCLEAN=${CLI_OUT}/dup" -P ${CLI_SCRIPT})
add_test(NAME cli_sound_speed_underflow_exit_2
  COMMAND ${CMAKE_COMMAND} "-DCOMMAND=${SPHFDEM_BIN};run;${CMAKE_CURRENT_SOURCE_DIR}/data/bad_duplicate_name.toml;--set;wall_box.0.name=\"floor\";--set;material.sound_speed=1e300;--out;${CLI_OUT}/c0"
          -DEXIT=2 "-DCONTAINS=sound_speed = 1e+300 m/s;stable step;overflow;allowed: at most"
          "-DABSENT=${CLI_OUT}/c0" "-DCLEAN=${CLI_OUT}/c0" -P ${CLI_SCRIPT})
set_tests_properties(cli_duplicate_name_exit_2 cli_sound_speed_underflow_exit_2 PROPERTIES LABELS unit)
# [terrain]: a DEM GDAL cannot read is refused before any work, naming the file (exit 2); a
# readable one is reported with its driver, grid and checksum.
add_test(NAME cli_bad_terrain_exit_2
  COMMAND ${CMAKE_COMMAND} "-DCOMMAND=${SPHFDEM_BIN};run;${CMAKE_CURRENT_SOURCE_DIR}/data/terrain_block.toml;--set;terrain.file=\"bad_range.toml\";--out;${CLI_OUT}/bad_terrain"
          -DEXIT=2 "-DCONTAINS=bad_range.toml: not a raster GDAL can read" "-DABSENT=${CLI_OUT}/bad_terrain"
          "-DCLEAN=${CLI_OUT}/bad_terrain" -P ${CLI_SCRIPT})
add_test(NAME cli_terrain_run
  COMMAND ${CMAKE_COMMAND} "-DCOMMAND=${SPHFDEM_BIN};run;${CMAKE_CURRENT_SOURCE_DIR}/data/terrain_block.toml;--set;run.end_time=0.01;--out;${CLI_OUT}/terrain"
          -DEXIT=0 "-DCONTAINS=# terrain: ;plane_10deg.asc (AAIGrid), 21 x 9 cells of 0.1 x 0.1 m;checksum;state hash"
          "-DPRESENT=${CLI_OUT}/terrain/run.json;${CLI_OUT}/terrain/terrain/snapshots.xdmf" "-DCLEAN=${CLI_OUT}/terrain" -P ${CLI_SCRIPT})
set_tests_properties(cli_bad_terrain_exit_2 cli_terrain_run PROPERTIES LABELS unit)
# The G62 stand-in terrain: the generator writes, byte for byte, the grid the g62_fan case runs on;
# an option out of its range is refused (exit 2) and writes nothing.
add_test(NAME cli_g62_terrain
  COMMAND ${CMAKE_COMMAND} "-DCOMMAND=${SPHFDEM_BIN};g62-terrain;--out;${CLI_OUT}/g62/g62_terrain.asc"
          -DEXIT=0 "-DCONTAINS=400 x 241 cells of 5 m;channel_gradient = 0.34"
          "-DSAME=${CLI_OUT}/g62/g62_terrain.asc;${CMAKE_SOURCE_DIR}/verification/g62_fan/g62_terrain.asc"
          "-DCLEAN=${CLI_OUT}/g62" -P ${CLI_SCRIPT})
add_test(NAME cli_g62_terrain_bad_option_exit_2
  COMMAND ${CMAKE_COMMAND} "-DCOMMAND=${SPHFDEM_BIN};g62-terrain;--out;${CLI_OUT}/g62_bad/x.asc;--bend-radius;5"
          -DEXIT=2 "-DCONTAINS=bend-radius" "-DABSENT=${CLI_OUT}/g62_bad/x.asc" "-DCLEAN=${CLI_OUT}/g62_bad" -P ${CLI_SCRIPT})
set_tests_properties(cli_g62_terrain cli_g62_terrain_bad_option_exit_2 PROPERTIES LABELS unit)
# A real DEM (issue 18, item 8): the Colima example runs to its end with its run-out maps
# (minutes: heavy).
add_test(NAME example_colima_debris
  COMMAND ${CMAKE_COMMAND} "-DCOMMAND=${SPHFDEM_BIN};run;${CMAKE_SOURCE_DIR}/examples/colima_debris.toml;--quiet;--out;${CLI_OUT}/colima"
          -DEXIT=0 "-DCONTAINS=state hash"
          "-DPRESENT=${CLI_OUT}/colima/maps/deposit_thickness.tif;${CLI_OUT}/colima/maps/speed_max.tif;${CLI_OUT}/colima/run.json"
          "-DCLEAN=${CLI_OUT}/colima" -P ${CLI_SCRIPT})
set_tests_properties(example_colima_debris PROPERTIES LABELS heavy RUN_SERIAL TRUE)
add_test(NAME cli_missing_scene_exit_2
  COMMAND ${CMAKE_COMMAND} "-DCOMMAND=${SPHFDEM_BIN};run;no_such_scene.toml;--out;${CLI_OUT}/missing"
          -DEXIT=2 "-DCONTAINS=no_such_scene.toml" "-DABSENT=${CLI_OUT}/missing" -P ${CLI_SCRIPT})
add_test(NAME cli_bad_option_exit_2
  COMMAND ${CMAKE_COMMAND} "-DCOMMAND=${SPHFDEM_BIN};run;x.toml;--threads;-3" -DEXIT=2 -P ${CLI_SCRIPT})
add_test(NAME cli_unstable_exit_3
  COMMAND ${CMAKE_COMMAND} "-DCOMMAND=${SPHFDEM_BIN};run;${CMAKE_CURRENT_SOURCE_DIR}/data/unstable_spring.toml;--out;${CLI_OUT}/unstable"
          -DEXIT=3 "-DCONTAINS=became unstable at step;mass (x);last good state"
          "-DPRESENT=${CLI_OUT}/unstable/run.json;${CLI_OUT}/unstable/snapshots/snapshots.xdmf;${CLI_OUT}/unstable/series.csv"
          "-DCLEAN=${CLI_OUT}/unstable" -P ${CLI_SCRIPT})
add_test(NAME cli_implicit_viscosity_not_converged_exit_3
  COMMAND ${CMAKE_COMMAND} "-DCOMMAND=${SPHFDEM_BIN};run;${CMAKE_SOURCE_DIR}/verification/poiseuille_bingham/bingham_plug.toml;--out;${CLI_OUT}/implicit;--set;sph.implicit_max_iterations=1;--set;run.end_time=1e-4"
          -DEXIT=3 "-DCONTAINS=became unstable at step;implicit viscous solve did not converge;implicit_max_iterations = 1"
          "-DPRESENT=${CLI_OUT}/implicit/run.json;${CLI_OUT}/implicit/snapshots/snapshots.xdmf;${CLI_OUT}/implicit/series.csv"
          "-DCLEAN=${CLI_OUT}/implicit" -P ${CLI_SCRIPT})
add_test(NAME cli_run_example
  COMMAND ${CMAKE_COMMAND} "-DCOMMAND=${SPHFDEM_BIN};run;${CMAKE_SOURCE_DIR}/examples/bar_wave.toml;--out;${CLI_OUT}/example"
          -DEXIT=0 "-DCONTAINS=[bar];youngs_modulus = 200000000000.0;state hash"
          "-DPRESENT=${CLI_OUT}/example/run.json;${CLI_OUT}/example/series.csv;${CLI_OUT}/example/snapshots/snapshots.xdmf"
          "-DCLEAN=${CLI_OUT}/example" -P ${CLI_SCRIPT})
add_test(NAME cli_schema
  COMMAND ${CMAKE_COMMAND} "-DCOMMAND=${SPHFDEM_BIN};schema" -DEXIT=0
          "-DCONTAINS=[run];end_time;youngs_modulus;Pa;kg/m^3;(required);checkpoint_interval;checkpoint_wall_interval" -P ${CLI_SCRIPT})
add_test(NAME cli_version
  COMMAND ${CMAKE_COMMAND} "-DCOMMAND=${SPHFDEM_BIN};--version" -DEXIT=0
          "-DCONTAINS=git revision;compiler;build type;flags" -P ${CLI_SCRIPT})
add_test(NAME cli_unknown_case_exit_2
  COMMAND ${CMAKE_COMMAND} "-DCOMMAND=${SPHFDEM_BIN};verify;no_such_case;--reports;${CLI_OUT}/reports_x" -DEXIT=2
          "-DCONTAINS=unknown verification case" -P ${CLI_SCRIPT})
add_test(NAME cli_bad_cohesive_stiffness_exit_2
  COMMAND ${CMAKE_COMMAND} "-DCOMMAND=${SPHFDEM_BIN};run;${CMAKE_CURRENT_SOURCE_DIR}/data/bad_cohesive_stiffness.toml;--out;${CLI_OUT}/bad_coh"
          -DEXIT=2 "-DCONTAINS=bad_cohesive_stiffness.toml:13:;stiffness = 5e+10;bilinear law breaks down" "-DABSENT=${CLI_OUT}/bad_coh"
          -P ${CLI_SCRIPT})
add_test(NAME cli_run_structure
  COMMAND ${CMAKE_COMMAND} "-DCOMMAND=${SPHFDEM_BIN};run;${CMAKE_CURRENT_SOURCE_DIR}/data/small_structure.toml;--out;${CLI_OUT}/structure"
          -DEXIT=0 "-DCONTAINS=[structure];# structure:;tetrahedra;state hash"
          "-DPRESENT=${CLI_OUT}/structure/run.json;${CLI_OUT}/structure/snapshots/snapshots.xdmf;${CLI_OUT}/structure/interfaces/snapshots.xdmf"
          "-DCLEAN=${CLI_OUT}/structure"
          -P ${CLI_SCRIPT})
add_test(NAME cli_run_gmsh_structure
  COMMAND ${CMAKE_COMMAND} "-DCOMMAND=${SPHFDEM_BIN};run;${CMAKE_CURRENT_SOURCE_DIR}/data/gmsh_structure.toml;--out;${CLI_OUT}/gmsh"
          -DEXIT=0 "-DCONTAINS=Gmsh mesh two_blocks.msh: 2 physical volumes;\"cohesive_elements\":1" "-DCLEAN=${CLI_OUT}/gmsh" -P ${CLI_SCRIPT})
add_test(NAME cli_bad_gmsh_exit_2
  COMMAND ${CMAKE_COMMAND} "-DCOMMAND=${SPHFDEM_BIN};run;${CMAKE_CURRENT_SOURCE_DIR}/data/gmsh_structure.toml;--set;structure.mesh_file=\"bad_token.msh\";--out;${CLI_OUT}/bad_gmsh"
          -DEXIT=2 "-DCONTAINS=bad_token.msh:31:;found \"x\"" "-DABSENT=${CLI_OUT}/bad_gmsh" -P ${CLI_SCRIPT})
set_tests_properties(cli_bad_cohesive_stiffness_exit_2 cli_run_structure cli_run_gmsh_structure cli_bad_gmsh_exit_2
  PROPERTIES LABELS unit)
set_tests_properties(cli_bad_key_exit_2 cli_bad_range_exit_2 cli_missing_scene_exit_2 cli_bad_option_exit_2
  cli_unstable_exit_3 cli_run_example cli_schema cli_version cli_unknown_case_exit_2 PROPERTIES LABELS unit)

add_test(NAME determinism_threads_cli
  COMMAND ${CMAKE_COMMAND} -DSPHFDEM=${SPHFDEM_BIN}
          -DSCENE=${CMAKE_CURRENT_SOURCE_DIR}/data/determinism_bar.toml
          -DOUT=${CLI_OUT}/determinism -P ${CMAKE_CURRENT_SOURCE_DIR}/cli/same_hash.cmake)
set_tests_properties(determinism_threads_cli PROPERTIES LABELS "unit;regression" RUN_SERIAL TRUE)

# --- unit: checkpoints and bit-identical restarts after SIGKILL (issue 14) ----------------------
# Each scene runs to its end (state hash A), again with checkpoints (A again), a third time
# killed after its first checkpoint and restarted: A again, and series.csv and the snapshot
# indices byte for byte the uninterrupted run's (tests/cli/restart_kill.py says how).
find_program(SPHFDEM_PYTHON3 python3 REQUIRED)
# The scenes: an inflow with outflow (restart/inflow.toml), a structure whose interfaces fail
# (restart/structure.toml), a flow striking a structure with boundary particles
# (restart/coupled.toml), and a Bingham flow on a DEM terrain with implicit viscosity and
# run-out maps (terrain_block.toml, whose maps are compared too), and a yielding Drucker-Prager
# soil (restart/soil.toml: stress tensor, its rate and plastic work as state), and a soil block
# sliding on Coulomb walls (soil_on_coulomb_bed.toml: the friction's normals and capacities are state).
# A deposit that falls asleep and a jet that wakes it (sleeping_slump.toml: the sleep flags and
# calm times are state). The bar of the README's quick
# start is a system without history, too short to kill: there the test checks only that
# checkpoints change nothing.
foreach(spec IN ITEMS "restart/inflow;0.06;--refusals" "restart/structure;0.02;" "restart/coupled;0.03;"
                      "terrain_block;0.01;" "restart/soil;0.03;" "soil_on_coulomb_bed;0.05;"
                      "sleeping_slump;0.5;")
  list(GET spec 0 file)
  list(GET spec 1 interval)
  list(GET spec 2 extra)
  get_filename_component(scene ${file} NAME)
  foreach(threads IN ITEMS 1 2)
    add_test(NAME restart_kill_${scene}_${threads}threads
      COMMAND ${SPHFDEM_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/cli/restart_kill.py ${SPHFDEM_BIN}
              ${CMAKE_CURRENT_SOURCE_DIR}/data/${file}.toml ${CLI_OUT}/restart_${scene}_${threads} ${threads}
              ${interval} ${extra})
    # The two-thread runs alone, as the determinism tests: two threaded processes on two cores
    # time-slice each other's parallel regions and crawl.
    set_tests_properties(restart_kill_${scene}_${threads}threads PROPERTIES LABELS unit TIMEOUT 600
                         ENVIRONMENT "OMP_WAIT_POLICY=PASSIVE")
    if(threads EQUAL 2)
      set_tests_properties(restart_kill_${scene}_${threads}threads PROPERTIES RUN_SERIAL TRUE)
    endif()
  endforeach()
endforeach()

add_test(NAME restart_checkpoints_change_nothing_bar
  COMMAND ${SPHFDEM_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/cli/restart_kill.py ${SPHFDEM_BIN}
          ${CMAKE_SOURCE_DIR}/examples/bar_wave.toml ${CLI_OUT}/restart_bar 1 2e-4 --no-kill)
set_tests_properties(restart_checkpoints_change_nothing_bar PROPERTIES LABELS unit)

# --- verification: one ctest per case, failing when its gate or its regression fails -------
# --- regression: its series against the blessed reference in reference_data/<case>/ --------
# The cases, and which are heavy, come from the harness's registry (case.cpp) when ctest starts.
set(SPHFDEM_BIN_PATH ${CMAKE_BINARY_DIR}/bin/sphfdem)
configure_file(cli/verification_cases.cmake.in ${CMAKE_CURRENT_BINARY_DIR}/verification_cases.cmake @ONLY)
set_property(DIRECTORY APPEND PROPERTY TEST_INCLUDE_FILES ${CMAKE_CURRENT_BINARY_DIR}/verification_cases.cmake)

# --- sphfdem report says plainly when a folder mixes revisions or misses cases (exit 1) --------
add_test(NAME cli_report_marks_mixed_revisions
  COMMAND ${CMAKE_COMMAND} -DSPHFDEM=${SPHFDEM_BIN} -DSOURCE=${CMAKE_SOURCE_DIR}
          -DWORK=${CLI_OUT}/mixed -P ${CMAKE_CURRENT_SOURCE_DIR}/cli/report_mixed_revisions.cmake)
set_tests_properties(cli_report_marks_mixed_revisions PROPERTIES LABELS unit)

# --- ParaView reads our XDMF (only where ParaView is installed; it is not a build dependency) --
find_program(SPHFDEM_PVPYTHON pvpython)
if(SPHFDEM_PVPYTHON)
  add_test(NAME paraview_opens_snapshots
    COMMAND ${SPHFDEM_PVPYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/paraview/open_xdmf.py
            ${CLI_OUT}/example/snapshots/snapshots.xdmf 101 100 21 displacement velocity axial_stress)
  set_tests_properties(cli_run_example PROPERTIES FIXTURES_SETUP example_run)
  set_tests_properties(paraview_opens_snapshots PROPERTIES LABELS unit FIXTURES_REQUIRED example_run)
  # The FDEM structure: blocks (tetrahedra with stresses) and interfaces (SDEG, MMIXDME).
  add_test(NAME paraview_opens_fdem_snapshots
    COMMAND ${SPHFDEM_PVPYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/paraview/open_fdem.py ${CLI_OUT}/structure)
  set_tests_properties(cli_run_structure PROPERTIES FIXTURES_SETUP structure_run)
  set_tests_properties(paraview_opens_fdem_snapshots PROPERTIES LABELS unit FIXTURES_REQUIRED structure_run)
endif()

# --- benchmark: a smoke run of the benchmark (one size, one repeat); figures are not gated -----
add_test(NAME benchmark_dambreak_smoke
  COMMAND ${SPHFDEM_BIN} bench dambreak --quick --repeats 1 --reports ${CMAKE_BINARY_DIR}/bench-reports)
set_tests_properties(benchmark_dambreak_smoke PROPERTIES LABELS benchmark RUN_SERIAL TRUE TIMEOUT 900)
add_test(NAME benchmark_sleeping_smoke
  COMMAND ${SPHFDEM_BIN} bench sleeping --quick --repeats 1 --reports ${CMAKE_BINARY_DIR}/bench-reports)
set_tests_properties(benchmark_sleeping_smoke PROPERTIES LABELS benchmark RUN_SERIAL TRUE TIMEOUT 900)

# --- the include rule of solver/ (scripts/check_layering.cmake): arrows point down, no cycles --
add_test(NAME layering COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${CMAKE_SOURCE_DIR} -P ${CMAKE_SOURCE_DIR}/scripts/check_layering.cmake)
set_tests_properties(layering PROPERTIES LABELS unit)

# --- unit: the readers' fuzz corpora replayed (tests/fuzz/; the fuzzers themselves with SPHFDEM_FUZZ)
add_subdirectory(fuzz)
