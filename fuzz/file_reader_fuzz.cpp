// libFuzzer target: the run-file reader (core/run_reader.hpp) and the FCLib reader
// (solvers/cd/fclib_io.hpp) on the same bytes, read as an HDF5 file (docs/fuzzing.md).
//
// Both readers open files by name (RunReader and libfclib call H5Fopen themselves), so the
// input is written to one temporary file per process and read back with everything each reader
// offers. RunFileError, FclibError (or any std::exception) is a refusal of bad input, exit 1
// or 2 on the command line; crashes, sanitizer reports, leaks and hangs are findings. HDF5 and
// libfclib are Debian's, not instrumented: a fault inside them shows only when it crashes.
#include "core/run_reader.hpp"
#include "solvers/cd/fclib_io.hpp"

#include <hdf5.h>

#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <string>

#include <fcntl.h>
#include <unistd.h>

namespace {

const std::filesystem::path& input_file() {
    static const std::filesystem::path path = [] {
        std::string name = (std::filesystem::temp_directory_path() / "grains_fuzz_XXXXXX").string();
        const int descriptor = mkstemp(name.data());
        if (descriptor < 0) {
            std::abort();
        }
        close(descriptor);
        return std::filesystem::path(name);
    }();
    return path;
}

struct RemoveAtExit {
    ~RemoveAtExit() {
        std::error_code ignored;
        std::filesystem::remove(input_file(), ignored);
    }
};

void write_input(const std::uint8_t* data, std::size_t size) {
    const int descriptor = open(input_file().c_str(), O_WRONLY | O_TRUNC | O_CLOEXEC);
    if (descriptor < 0) {
        std::abort();
    }
    std::size_t done = 0;
    while (done < size) {
        const ssize_t n = write(descriptor, data + done, size - done);
        if (n <= 0) {
            std::abort();
        }
        done += static_cast<std::size_t>(n);
    }
    close(descriptor);
}

template <int D>
void read_frames(const grains::RunReader& run) {
    (void)run.walls<D>();
    (void)run.box<D>();
    for (std::size_t k = 0; k < run.frame_count(); ++k) {
        try {
            (void)run.frame_time(k);
            (void)run.read_state<D>(k);
            (void)run.read_contacts<D>(k);
            for (const std::string& name : run.grain_count_names(k)) {
                (void)run.read_grain_counts(k, name);
            }
        } catch (const std::exception&) {
            // One bad frame: the others are still read.
        }
    }
}

void read_run(const std::filesystem::path& file) {
    try {
        const grains::RunReader run(file);
        (void)run.grain_properties();
        if (run.dimension() == 2) {
            read_frames<2>(run);
        } else {
            read_frames<3>(run);
        }
        (void)run.read_series("time");
        for (const std::string& name : run.series_names()) {
            (void)run.read_series(name);
        }
    } catch (const std::exception&) {
        // Refused as bad input.
    }
}

void read_problem(const std::filesystem::path& file) {
    try {
        (void)grains::cd::read_fclib(file);
    } catch (const std::exception&) {
        // Refused as bad input.
    }
}

} // namespace

extern "C" int LLVMFuzzerInitialize(int* /*argc*/, char*** /*argv*/) {
    // The program silences HDF5 the same way (problems/cli/main.cpp).
    H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
    static RemoveAtExit remove_at_exit;
    return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    write_input(data, size);
    read_run(input_file());
    read_problem(input_file());
    return 0;
}
