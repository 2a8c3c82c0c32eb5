cmake_minimum_required(VERSION 3.25)
project(grains VERSION 0.1.0 DESCRIPTION "Discrete simulation of granular materials" LANGUAGES C CXX)  # C: FindHDF5 probes with a C compiler

# ---------------------------------------------------------------------------------------------
# Options
option(GRAINS_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(GRAINS_WERROR "Treat compiler warnings as errors" ON)
option(GRAINS_TESTS "Build the Catch2 tests" ON)
option(GRAINS_BENCHMARKS "Build the benchmark programs (bench/)" ON)
option(GRAINS_FUZZ "Build the libFuzzer targets (fuzz/, clang only, docs/fuzzing.md)" OFF)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
list(APPEND CMAKE_MODULE_PATH "${CMAKE_CURRENT_SOURCE_DIR}/cmake")

# ---------------------------------------------------------------------------------------------
# Dependencies: Debian 12 packages only (see setup.sh), nothing downloaded at configure time.
find_package(Eigen3 3.4 REQUIRED NO_MODULE)             # libeigen3-dev
find_package(CHOLMOD REQUIRED)                          # libsuitesparse-dev (cmake/FindCHOLMOD)
find_package(Boost 1.74 REQUIRED COMPONENTS graph)      # libboost-graph-dev
find_package(HDF5 REQUIRED COMPONENTS C)                # libhdf5-dev
find_package(tomlplusplus 3 REQUIRED)                   # libtomlplusplus-dev
find_package(CLI11 2 REQUIRED)                          # libcli11-dev
find_package(fclib 3 REQUIRED CONFIG)                   # libfclib-dev (FCLib problems, cd)
# fclib-config.cmake ends with set(CMAKE_CXX_STANDARD ): restore the project's standard.
set(CMAKE_CXX_STANDARD 20)
find_package(OpenMP REQUIRED COMPONENTS CXX)
if(GRAINS_TESTS)
  find_package(Catch2 2.13 REQUIRED)                    # catch2 (v2, single header)
endif()

# ---------------------------------------------------------------------------------------------
# Flags shared by every target of the project.
add_library(grains_flags INTERFACE)
target_compile_options(grains_flags INTERFACE
  -Wall -Wextra -Wpedantic -Wshadow -Wnon-virtual-dtor
  # Determinism: no fused multiply-add contraction, so that the same source gives the same
  # rounding whatever the optimiser decides (see docs/architecture.md, "Determinism").
  -ffp-contract=off)
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_CXX_COMPILER_VERSION VERSION_LESS 13)
  # GCC 12 reports a false -Wrestrict on `"literal" + std::string&&` at -O3 (GCC bug 105329).
  target_compile_options(grains_flags INTERFACE -Wno-restrict)
endif()
if(GRAINS_WERROR)
  target_compile_options(grains_flags INTERFACE -Werror)
endif()
target_compile_options(grains_flags INTERFACE $<$<CONFIG:Release>:-O3>)
if(GRAINS_SANITIZE)
  # Three of UBSan's checks are left out: together they were 45 % of the instrumented compile
  # time (solvers/cd/contact_dynamics.cpp: 47 s with them, 26 s without) and each is covered
  # otherwise. A null dereference faults, and ASan reports the fault with its stack; `vptr`
  # checks the dynamic type behind virtual calls and downcasts, and the project downcasts
  # nothing (a call on a destroyed object is ASan's use-after-free); a misaligned access is
  # harmless on x86-64 but for SSE loads of Eigen's fixed-size types, which fault.
  target_compile_options(grains_flags INTERFACE
    -fsanitize=address,undefined -fno-sanitize=vptr,null,alignment -fno-omit-frame-pointer
    -fno-sanitize-recover=undefined)
  # The programs are linked as position-dependent executables: the suite starts one process
  # per test case (about 200), and a sanitized position-independent test program spent a third
  # of its 0.3 s start-up applying its million relative relocations (0.31 s → 0.22 s per
  # process). The instrumentation is the same; only the load address is fixed.
  target_link_options(grains_flags INTERFACE -fsanitize=address,undefined -no-pie)
endif()
if(GRAINS_FUZZ)
  # Coverage for libFuzzer and the sanitizers in every library the fuzz targets link; the
  # targets add -fsanitize=fuzzer at link (fuzz/CMakeLists.txt).
  target_compile_options(grains_flags INTERFACE
    -fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer
    -fno-sanitize-recover=undefined)
  target_link_options(grains_flags INTERFACE -fsanitize=address,undefined)
endif()
target_compile_definitions(grains_flags INTERFACE GRAINS_VERSION="${PROJECT_VERSION}")

# Sources are gathered per folder: a file's folder says which library it belongs to.
function(grains_library name folder)
  file(GLOB_RECURSE _sources CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/${folder}/*.cpp")
  list(FILTER _sources EXCLUDE REGEX "/problems/cli/main\\.cpp$")
  if(_sources)
    add_library(${name} STATIC ${_sources})
  else()
    add_library(${name} INTERFACE)
  endif()
endfunction()

# Links a grains library to its dependencies, whether it has sources yet or not.
function(grains_link name)
  get_target_property(_type ${name} TYPE)
  if(_type STREQUAL "INTERFACE_LIBRARY")
    target_link_libraries(${name} INTERFACE ${ARGN})
  else()
    target_link_libraries(${name} PUBLIC ${ARGN})
  endif()
endfunction()

grains_library(grains_core core)
target_include_directories(grains_core PUBLIC "${CMAKE_CURRENT_SOURCE_DIR}")
target_link_libraries(grains_core PUBLIC grains_flags Eigen3::Eigen Boost::graph HDF5::HDF5
                                         tomlplusplus::tomlplusplus OpenMP::OpenMP_CXX
                                         CHOLMOD::CHOLMOD)

grains_library(grains_laws laws)
grains_link(grains_laws grains_core)

grains_library(grains_solvers solvers)
grains_link(grains_solvers grains_core grains_laws FCLIB::fclib)

grains_library(grains_problems problems)
grains_link(grains_problems grains_solvers CLI11::CLI11)
# Scenes built into the program (`grains demo`), embedded from their .toml files.
file(READ "${CMAKE_CURRENT_SOURCE_DIR}/problems/scenes/two_grains.toml" GRAINS_SCENE_TWO_GRAINS)
file(READ "${CMAKE_CURRENT_SOURCE_DIR}/problems/scenes/plane_shear_demo.toml"
     GRAINS_SCENE_PLANE_SHEAR_DEMO)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS
             "${CMAKE_CURRENT_SOURCE_DIR}/problems/scenes/two_grains.toml"
             "${CMAKE_CURRENT_SOURCE_DIR}/problems/scenes/plane_shear_demo.toml")
configure_file(problems/scenes/builtin_scenes.hpp.in
               "${CMAKE_CURRENT_BINARY_DIR}/generated/problems/scenes/builtin_scenes.hpp" @ONLY)
# The Python scripts the program carries and writes beside its reports: `grains compare`'s
# plots, `grains picture`'s force chains, `grains study`'s fits. grains_embed_script(VARIABLE
# SCRIPT TEMPLATE) reads SCRIPT into VARIABLE and configures TEMPLATE (a .hpp.in) into the
# generated headers, re-run when the script changes.
function(grains_embed_script variable script template)
  file(READ "${CMAKE_CURRENT_SOURCE_DIR}/${script}" ${variable})
  set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS
               "${CMAKE_CURRENT_SOURCE_DIR}/${script}")
  string(REGEX REPLACE "\\.in$" "" header "${template}")
  configure_file(${template} "${CMAKE_CURRENT_BINARY_DIR}/generated/${header}" @ONLY)
endfunction()
grains_embed_script(GRAINS_PLOT_RUNS problems/compare/plot_runs.py
                    problems/compare/plot_script.hpp.in)
grains_embed_script(GRAINS_FORCE_CHAINS problems/cli/force_chains.py
                    problems/cli/picture_script.hpp.in)
grains_embed_script(GRAINS_PLOT_STUDY problems/study/plot_study.py
                    problems/study/plot_study_script.hpp.in)
target_include_directories(grains_problems PUBLIC "${CMAKE_CURRENT_BINARY_DIR}/generated")
# `grains validate` reads the validation cases' scene files from the source tree (or --source).
# It runs md's and ed's Catch2 suites through the test program of this build tree (or --tests).
target_compile_definitions(grains_problems PRIVATE GRAINS_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                                                   GRAINS_BINARY_DIR="${PROJECT_BINARY_DIR}")

add_executable(grains problems/cli/main.cpp)
target_link_libraries(grains PRIVATE grains_problems)

if(GRAINS_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(GRAINS_BENCHMARKS)
  add_subdirectory(bench)
endif()
if(GRAINS_FUZZ)
  add_subdirectory(fuzz)
endif()
