# Benchmark programs: not tests, not run by CI. Each bench/*.cpp is one program
# (grains_bench_<name>); docs/performance.md gives the command that reproduces each figure.
file(GLOB GRAINS_BENCH_SOURCES CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/*.cpp")
foreach(source ${GRAINS_BENCH_SOURCES})
  get_filename_component(name "${source}" NAME_WE)
  add_executable(grains_bench_${name} "${source}")
  target_link_libraries(grains_bench_${name} PRIVATE grains_problems)
endforeach()
