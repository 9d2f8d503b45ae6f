# Fuzzing the input readers (issue 14, item 4): one libFuzzer harness per reader, and the replay
# of each harness's committed corpus (tests/fuzz/corpus/<reader>/) as a unit ctest. README,
# "Fuzzing the readers"; scripts/fuzz.sh runs the fuzzers.
set(SPHFDEM_FUZZ_READERS scene stl obj gmsh dem_asc dem_tif)

# --- replay: every build, with the ordinary compiler and no libFuzzer ------------------------
# A finding aborts and an uncaught exception terminates the driver, so the test can fail.
foreach(reader IN LISTS SPHFDEM_FUZZ_READERS)
  add_executable(sphfdem_fuzz_replay_${reader} fuzz_${reader}.cpp replay_main.cpp)
  target_compile_options(sphfdem_fuzz_replay_${reader} PRIVATE ${SPHFDEM_WARNINGS})
  target_link_libraries(sphfdem_fuzz_replay_${reader} PRIVATE sphfdem_solver)
  add_test(NAME fuzz_replay_${reader}
           COMMAND sphfdem_fuzz_replay_${reader} ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${reader})
  set_tests_properties(fuzz_replay_${reader} PROPERTIES LABELS unit)
endforeach()

# --- the fuzzers: SPHFDEM_FUZZ=ON with clang (the `fuzz` preset) ------------------------------
if(SPHFDEM_FUZZ)
  # The readers alone, instrumented for coverage (fuzzer-no-link) and checked by ASan and UBSan
  # (every UBSan report fatal, so that libFuzzer keeps the input). Only these sources: building
  # the whole solver instrumented (CGAL, the SPH kernels) would cost minutes and find nothing
  # the readers can reach.
  set(SPHFDEM_FUZZ_FLAGS -fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer -g)
  set(SOLVER ${CMAKE_SOURCE_DIR}/solver)
  add_library(sphfdem_fuzz_readers STATIC
    ${SOLVER}/core/error.cpp
    ${SOLVER}/core/fixed_order_sum.cpp
    ${SOLVER}/core/state_hash.cpp
    ${SOLVER}/scene/parameter.cpp
    ${SOLVER}/scene/scene.cpp
    ${SOLVER}/scene/scene_reader.cpp
    ${SOLVER}/fdem/cohesive_law.cpp
    ${SOLVER}/geometry/triangle_mesh.cpp
    ${SOLVER}/geometry/block_mesh.cpp
    ${SOLVER}/geometry/gmsh_reader.cpp
    ${SOLVER}/io/dem_raster.cpp)
  target_include_directories(sphfdem_fuzz_readers PUBLIC ${SOLVER})
  target_compile_options(sphfdem_fuzz_readers PRIVATE ${SPHFDEM_WARNINGS} ${SPHFDEM_FUZZ_FLAGS} -fsanitize=fuzzer-no-link)
  target_link_libraries(sphfdem_fuzz_readers
    PUBLIC Eigen3::Eigen nlohmann_json::nlohmann_json
    PRIVATE tomlplusplus::tomlplusplus GDAL::GDAL)
  set(SPHFDEM_FUZZERS "")
  foreach(reader IN LISTS SPHFDEM_FUZZ_READERS)
    add_executable(sphfdem_fuzz_${reader} fuzz_${reader}.cpp)
    target_compile_options(sphfdem_fuzz_${reader} PRIVATE ${SPHFDEM_WARNINGS} ${SPHFDEM_FUZZ_FLAGS} -fsanitize=fuzzer)
    target_link_options(sphfdem_fuzz_${reader} PRIVATE ${SPHFDEM_FUZZ_FLAGS} -fsanitize=fuzzer)
    target_link_libraries(sphfdem_fuzz_${reader} PRIVATE sphfdem_fuzz_readers)
    list(APPEND SPHFDEM_FUZZERS sphfdem_fuzz_${reader})
  endforeach()
  add_custom_target(sphfdem_fuzzers DEPENDS ${SPHFDEM_FUZZERS})
endif()
