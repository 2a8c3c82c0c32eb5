// The cross-method validation cases (validation/cross/README.md), run from the registry of
// problems/validation/validation_case.hpp that `grains validate` runs too: each test requires
// every check of its case. The quick variants run with the suite (the gas and the pile, a few
// seconds each, are hidden with the full variants: `grains_tests "[cross]"` runs them all).
#include "problems/validation/validation_case.hpp"

#include <catch2/catch.hpp>

#include <unistd.h>

namespace {

using namespace grains;

void require_case(const std::string& id, ValidationSize size) {
    ValidationContext context;
    context.size = size;
    context.source_dir = GRAINS_SOURCE_DIR;
    context.scratch_dir =
        std::filesystem::temp_directory_path() / ("grains_cross_" + std::to_string(getpid()));
    const ValidationOutcome outcome = validation_case(id).run(context);
    for (const std::string& note : outcome.notes) {
        UNSCOPED_INFO(note);
    }
    REQUIRE(!outcome.checks.empty());
    for (const ValidationCheck& c : outcome.checks) {
        INFO(c.quantity << ": measured " << c.measured << ", reference " << c.reference << " ("
                        << c.source << "), tolerance " << c.tolerance);
        CHECK(c.passed);
    }
    std::filesystem::remove_all(context.scratch_dir);
}

} // namespace

TEST_CASE("cross: binary collisions, md converges to cd and ed as k_n grows",
          "[validation][cross]") {
    require_case("cross/binary-collision", ValidationSize::quick);
}

TEST_CASE("cross: a grain on an incline, md and cd against the analytic accelerations",
          "[validation][cross]") {
    require_case("cross/incline", ValidationSize::quick);
}

TEST_CASE("cross: Newton's cradle, what each method conserves", "[validation][cross]") {
    require_case("cross/newton-cradle", ValidationSize::quick);
}

TEST_CASE("cross: a settled pile, md and cd agree on Φ, z* and the wall loads",
          "[validation][cross][.][long]") {
    require_case("cross/settled-pile", ValidationSize::quick);
}

TEST_CASE("cross: a cooling gas, ed and stiff md agree on T(t) (quick)",
          "[validation][cross][.][long]") {
    require_case("cross/cooling-gas", ValidationSize::quick);
}

TEST_CASE("cross: binary collisions, k_n from 1e4 to 1e8 (full)", "[validation][cross][.][long]") {
    require_case("cross/binary-collision", ValidationSize::full);
}

TEST_CASE("cross: a cooling gas, 4 x 1000 disks to t_0 (full)", "[validation][cross][.][long]") {
    require_case("cross/cooling-gas", ValidationSize::full);
}
