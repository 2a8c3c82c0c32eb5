// Assembling the local form of a global FCLib problem (W = Hᵀ M⁻¹ H) gives bitwise the same W
// and q with 1 and 2 OpenMP threads, so that grains solve (and the benchmark's sweep counts)
// do not depend on the threads. Spheres-i099-356-679 has a non-diagonal M and 1068 local rows:
// large enough for Eigen to split a dense product across threads.
#include "solvers/cd/fclib_io.hpp"

#include <catch2/catch.hpp>
#include <omp.h>

#include <filesystem>

// FCLib 3.1.0's fclib_read_global allocates 72 bytes that fclib_delete_global does not free (a
// leak of the library, reported by LeakSanitizer in the asan preset): suppressed by name, for
// that function only. LeakSanitizer reads this hook from the executable; other builds ignore it.
extern "C" const char* __lsan_default_suppressions() {
    return "leak:fclib_read_global\n";
}

namespace {

const std::filesystem::path spheres =
    std::filesystem::path(GRAINS_SOURCE_DIR) / "validation" / "fclib" / "Spheres-i099-356-679.hdf5";

grains::cd::FclibProblem read_with(int threads) {
    const int before = omp_get_max_threads();
    omp_set_num_threads(threads);
    grains::cd::FclibProblem p = grains::cd::read_fclib(spheres);
    omp_set_num_threads(before);
    return p;
}

} // namespace

TEST_CASE("global FCLib assembly does not depend on the threads", "[solvers][cd][fclib]") {
    if (!std::filesystem::exists(spheres)) {
        WARN("no " << spheres << ": skipped");
        return;
    }
    const grains::cd::FclibProblem one = read_with(1);
    const grains::cd::FclibProblem two = read_with(2);
    REQUIRE(one.assembled_from_global);
    REQUIRE(one.W.size() == two.W.size());
    std::size_t different = 0;
    for (std::size_t k = 0; k < one.W.size(); ++k) {
        different += one.W[k].row != two.W[k].row || one.W[k].column != two.W[k].column ||
                     one.W[k].value != two.W[k].value;
    }
    CHECK(different == 0);
    CHECK(one.q == two.q);
}
