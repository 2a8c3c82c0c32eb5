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
# Catch2's own main trips GCC 12's -Wmaybe-uninitialized inside std::function at -O1 (the asan
# preset); the warning is in the framework, not in the project's code. It is compiled without
# optimisation: it only parses the command line and runs the cases, and at -O3 it was the
# longest file of a clean build.
set_source_files_properties(main.cpp PROPERTIES COMPILE_OPTIONS "-Wno-maybe-uninitialized;-O0")

include(Catch)
catch_discover_tests(grains_tests
  WORKING_DIRECTORY "${CMAKE_CURRENT_BINARY_DIR}"
  PROPERTIES TIMEOUT 600)
