# libFuzzer targets (docs/fuzzing.md), built by the fuzz preset only: clang, every library they
# link compiled with -fsanitize=fuzzer-no-link,address,undefined (the project flags), the
# targets linked with -fsanitize=fuzzer, which supplies main().

# The scene reader with --set overrides: grains_core alone.
add_executable(grains_fuzz_scene scene_reader_fuzz.cpp)
target_link_libraries(grains_fuzz_scene PRIVATE grains_core)
target_link_options(grains_fuzz_scene PRIVATE -fsanitize=fuzzer)

# The run-file and FCLib readers: the FCLib reader is compiled in by itself rather than linking
# grains_solvers, whose other sources (the methods) the target does not use and CI would
# compile for nothing.
add_executable(grains_fuzz_files file_reader_fuzz.cpp
                                 "${PROJECT_SOURCE_DIR}/solvers/cd/fclib_io.cpp")
target_link_libraries(grains_fuzz_files PRIVATE grains_core FCLIB::fclib)
target_link_options(grains_fuzz_files PRIVATE -fsanitize=fuzzer)
