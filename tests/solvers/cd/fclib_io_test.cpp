// solvers/cd/fclib_io: the FCLib reader on files that are not what they claim. libfclib's own
// readers end the process (exit(1)) on any failing HDF5 call and size their buffers from the
// file's claims; read_fclib throws FclibError instead (bad input: `grains solve` exits 1).
#include "solvers/cd/fclib_io.hpp"

#include <catch2/catch.hpp>
#include <hdf5.h>

#include <filesystem>
#include <string>
#include <unistd.h>

using namespace grains::cd;

namespace {

const std::filesystem::path local_problem =
    std::filesystem::path(GRAINS_SOURCE_DIR) / "validation/fclib/fclib-local_problem_test.hdf5";

// A copy of the local test problem, changed by `edit` on the open file.
template <class Edit>
std::filesystem::path edited_copy(const std::string& name, Edit edit) {
    const std::filesystem::path copy = std::filesystem::temp_directory_path() /
                                       ("grains_fclib_io_" + std::to_string(getpid()) + name);
    std::filesystem::copy_file(local_problem, copy,
                               std::filesystem::copy_options::overwrite_existing);
    const hid_t file = H5Fopen(copy.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
    REQUIRE(file >= 0);
    edit(file);
    REQUIRE(H5Fclose(file) >= 0);
    return copy;
}

void write_int(hid_t file, const char* name, int value) {
    const hid_t dataset = H5Dopen2(file, name, H5P_DEFAULT);
    REQUIRE(dataset >= 0);
    REQUIRE(H5Dwrite(dataset, H5T_NATIVE_INT, H5S_ALL, H5S_ALL, H5P_DEFAULT, &value) >= 0);
    H5Dclose(dataset);
}

int read_int(const std::filesystem::path& path, const char* name) {
    const hid_t file = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
    const hid_t dataset = H5Dopen2(file, name, H5P_DEFAULT);
    int value = -1;
    H5Dread(dataset, H5T_NATIVE_INT, H5S_ALL, H5S_ALL, H5P_DEFAULT, &value);
    H5Dclose(dataset);
    H5Fclose(file);
    return value;
}

std::string refusal(const std::filesystem::path& path) {
    try {
        (void)read_fclib(path);
    } catch (const FclibError& e) {
        std::filesystem::remove(path);
        return e.what();
    }
    std::filesystem::remove(path);
    return "read without an error";
}

} // namespace

TEST_CASE("read_fclib reads the local test problem", "[solvers][cd][fclib]") {
    const FclibProblem p = read_fclib(local_problem);
    CHECK(p.dimension == 3);
    CHECK(p.contacts > 0);
    CHECK(p.q.size() == 3 * p.contacts);
    CHECK(p.mu.size() == p.contacts);
    CHECK(!p.W.empty());
}

TEST_CASE("read_fclib refuses a problem missing a dataset with FclibError, not exit(1)",
          "[solvers][cd][fclib]") {
    const std::filesystem::path file = edited_copy("missing.hdf5", [](hid_t f) {
        REQUIRE(H5Ldelete(f, "/fclib_local/vectors/mu", H5P_DEFAULT) >= 0);
    });
    CHECK(refusal(file).find("no dataset /fclib_local/vectors/mu") != std::string::npos);
}

TEST_CASE("read_fclib refuses sizes that disagree with the data on disk", "[solvers][cd][fclib]") {
    const int m = read_int(local_problem, "/fclib_local/W/m");
    REQUIRE(m > 0);
    // W and q claim 3000 more rows than the file holds: libfclib read them into buffers of
    // the claimed size and used the uninitialised rest.
    const std::filesystem::path longer = edited_copy("longer.hdf5", [m](hid_t f) {
        write_int(f, "/fclib_local/W/m", m + 3000);
        write_int(f, "/fclib_local/W/n", m + 3000);
    });
    const std::string message = refusal(longer);
    INFO(message);
    CHECK(message.find("/fclib_local/") != std::string::npos);
    CHECK(message.find("expected") != std::string::npos);

    const std::filesystem::path no_dimension =
        edited_copy("spacedim.hdf5", [](hid_t f) { write_int(f, "/fclib_local/spacedim", 0); });
    CHECK(refusal(no_dimension).find("spacedim is 0, not 2 or 3") != std::string::npos);

    const std::filesystem::path storage =
        edited_copy("storage.hdf5", [](hid_t f) { write_int(f, "/fclib_local/W/nz", -7); });
    CHECK(refusal(storage).find("unknown storage (nz = -7)") != std::string::npos);
}
