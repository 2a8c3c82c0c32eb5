# One Catch2 executable for the whole suite; each TEST_CASE becomes a CTest test, so that
# `ctest -j2` runs them in parallel and a failure names the case. Test files mirror the source
# folders: tests/core/x_test.cpp tests core/x.{hpp,cpp}.
file(GLOB_RECURSE GRAINS_TEST_SOURCES CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp")
add_executable(grains_tests main.cpp ${GRAINS_TEST_SOURCES})
target_link_libraries(grains_tests PRIVATE grains_problems Catch2::Catch2)
target_compile_definitions(grains_tests PRIVATE
  GRAINS_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  GRAINS_CLI="$<TARGET_FILE:grains>")
add_dependencies(grains_tests grains)
# The test files share their heavy headers (Catch2, Eigen, the solvers' templates): compiled
# one translation unit per folder (tests/core, tests/solvers/md, ...), they parse them once per
# folder, not once per file — most of a clean build's time went to that parsing. A folder's
# files thus share one scope: their file-local helpers need distinct names (a clash is a
# compile error, never a silent change), and a `using namespace` stays within its folder.
# -DGRAINS_UNITY_TESTS=OFF compiles them one by one (faster when editing a single test file).
option(GRAINS_UNITY_TESTS "Compile the test files one translation unit per folder" ON)
set_target_properties(grains_tests PROPERTIES UNITY_BUILD ${GRAINS_UNITY_TESTS}
                                              UNITY_BUILD_MODE GROUP)
foreach(source IN LISTS GRAINS_TEST_SOURCES)
  get_filename_component(folder "${source}" DIRECTORY)
  file(RELATIVE_PATH group "${CMAKE_CURRENT_SOURCE_DIR}" "${folder}")
  string(REPLACE "/" "_" group "${group}")
  set_source_files_properties("${source}" PROPERTIES UNITY_GROUP "${group}")
endforeach()
# Catch2's own main trips GCC 12's -Wmaybe-uninitialized inside std::function at -O1 (the asan
# preset); the warning is in the framework, not in the project's code. It is compiled without
# optimisation: it only parses the command line and runs the cases, and at -O3 it was the
# longest file of a clean build.
set_source_files_properties(main.cpp PROPERTIES COMPILE_OPTIONS "-Wno-maybe-uninitialized;-O0"
  SKIP_UNITY_BUILD_INCLUSION ON)

include(Catch)
catch_discover_tests(grains_tests
  WORKING_DIRECTORY "${CMAKE_CURRENT_BINARY_DIR}"
  PROPERTIES TIMEOUT 600)
