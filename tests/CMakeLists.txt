# One Catch2 executable for the whole suite; each TEST_CASE becomes a CTest test, so that
# `ctest -j2` runs them in parallel and a failure names the case. Test files mirror the source
# folders: tests/core/x_test.cpp tests core/x.{hpp,cpp}.
file(GLOB_RECURSE GRAINS_TEST_SOURCES CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp")

# Test files whose cases set up a scene or a file, call the libraries once and compare: their own
# code runs for a negligible part of their time. Under the sanitizers (asan preset) they are
# compiled at -O0: a third to a half less compile time (tests/core under ASan 85 s → 39 s; the
# test objects were 40 % of the CI's ASan build). The libraries and the other test files keep
# the preset's -O1; all are instrumented alike (ASan + UBSan, line tables). The other files
# run their own loops (brute-force references over all pairs, Eigen arithmetic per step or per
# sample): at -O0 under ASan their cases ran 2 to 20 times slower (neighbour search against
# brute force 7 s → 135 s, ed's event times against brute force 5 s → 51 s, ed's gas and md's
# gas 3-5 times), which costs more than the compile time saved. A new file keeps the preset's
# optimisation until measured (ctest's times of both builds, side by side).
set(GRAINS_TESTS_UNOPTIMISED_UNDER_SANITIZERS
  core/boundary_motion_test.cpp
  core/contact_components_test.cpp core/contact_geometry_test.cpp core/contact_network_test.cpp
  core/initial_overlaps_test.cpp
  core/measurements_test.cpp core/method_test.cpp
  core/packing_measures_test.cpp core/run_loop_test.cpp core/run_reader_test.cpp
  core/run_writer_test.cpp core/scene_limits_test.cpp core/scene_reader_test.cpp
  core/scene_test.cpp core/step_grid_test.cpp core/xdmf_test.cpp
  laws/coulomb_test.cpp laws/hertz_damping_test.cpp laws/hertz_impact_test.cpp
  laws/hertz_mindlin_test.cpp laws/linear_dashpot_test.cpp laws/tangential_history_test.cpp
  problems/cli_test.cpp problems/compare_test.cpp problems/measure_command_test.cpp
  problems/picture_test.cpp problems/regime_test.cpp
  solvers/cd/boundary_test.cpp solvers/cd/collision_test.cpp solvers/cd/coulomb_local_test.cpp
  solvers/cd/cradle_test.cpp solvers/cd/fclib_io_test.cpp
  solvers/cd/incline_test.cpp solvers/cd/pile_test.cpp
  solvers/ed/ed_boundary_test.cpp solvers/ed/event_driven_test.cpp
  solvers/free/free_flight_test.cpp validation/measurements/measurements_test.cpp)

# The test files share their heavy headers (Catch2, Eigen, the solvers' templates): compiled
# one translation unit per folder (tests/core, tests/solvers/md, ...), they parse them once per
# folder, not once per file — most of a clean build's time went to that parsing. A folder's
# files thus share one scope: their file-local helpers need distinct names (a clash is a
# compile error, never a silent change), and a `using namespace` stays within its folder.
# The files compiled at -O0 under the sanitizers are a second target (an object library: a
# unity source has one set of flags), so a folder may give two translation units.
# -DGRAINS_UNITY_TESTS=OFF compiles them one by one (faster when editing a single test file).
option(GRAINS_UNITY_TESTS "Compile the test files one translation unit per folder" ON)
add_executable(grains_tests main.cpp)
add_library(grains_tests_unoptimised OBJECT)
foreach(target grains_tests grains_tests_unoptimised)
  target_link_libraries(${target} PRIVATE grains_problems Catch2::Catch2)
  target_compile_definitions(${target} PRIVATE
    GRAINS_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    GRAINS_CLI="$<TARGET_FILE:grains>")
  set_target_properties(${target} PROPERTIES UNITY_BUILD ${GRAINS_UNITY_TESTS}
                                             UNITY_BUILD_MODE GROUP)
endforeach()
target_link_libraries(grains_tests PRIVATE grains_tests_unoptimised)
if(GRAINS_SANITIZE)
  target_compile_options(grains_tests_unoptimised PRIVATE -O0)
endif()
foreach(source IN LISTS GRAINS_TEST_SOURCES)
  file(RELATIVE_PATH relative "${CMAKE_CURRENT_SOURCE_DIR}" "${source}")
  get_filename_component(group "${relative}" DIRECTORY)
  string(REPLACE "/" "_" group "${group}")
  set_source_files_properties("${source}" PROPERTIES UNITY_GROUP "${group}")
  if(relative IN_LIST GRAINS_TESTS_UNOPTIMISED_UNDER_SANITIZERS)
    target_sources(grains_tests_unoptimised PRIVATE "${source}")
  else()
    target_sources(grains_tests PRIVATE "${source}")
  endif()
endforeach()
# Catch2's own main trips GCC 12's -Wmaybe-uninitialized inside std::function at -O1 (the asan
# preset); the warning is in the framework, not in the project's code. It is compiled without
# optimisation: it only parses the command line and runs the cases, and at -O3 it was the
# longest file of a clean build.
set_source_files_properties(main.cpp PROPERTIES
  COMPILE_OPTIONS "$<$<CXX_COMPILER_ID:GNU>:-Wno-maybe-uninitialized>;-O0"
  SKIP_UNITY_BUILD_INCLUSION ON)
# The CLI tests run the `grains` program of the same tree: the test program's link waits for
# it, its compilation does not (a target dependency would hold every test file until the
# libraries and the program are linked, leaving a core idle meanwhile).
set_property(TARGET grains_tests APPEND PROPERTY LINK_DEPENDS "$<TARGET_FILE:grains>")

include(Catch)
catch_discover_tests(grains_tests
  WORKING_DIRECTORY "${CMAKE_CURRENT_BINARY_DIR}"
  PROPERTIES TIMEOUT 600)
