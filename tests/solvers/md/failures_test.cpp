// validation/md/failures: what md does with a time step far too large (stops with a diagnostic
// and keeps the frames written), a requested step above τ_c/10 (refused), and initial overlaps
// (refused unless allowed), through the grains program (validation/md/failures/README.md).
#include "tests/solvers/md/md_validation_support.hpp"

#include "core/run_reader.hpp"

#include <cmath>
#include <numbers>

using namespace grains;
using namespace grains::md_validation;

namespace {

const std::string too_large = case_file("failures/too_large_timestep.toml").string();
const std::string overlapping = case_file("failures/initial_overlap.toml").string();

// The number that follows `label` in `text`; NaN if absent.
double number_after(const std::string& text, const std::string& label) {
    const std::size_t at = text.find(label);
    if (at == std::string::npos) {
        return std::nan("");
    }
    try {
        return std::stod(text.substr(at + label.size()));
    } catch (const std::exception&) {
        return std::nan("");
    }
}

void remove_run(const std::filesystem::path& h5) {
    std::filesystem::remove(h5);
    std::filesystem::remove(std::filesystem::path(h5).replace_extension(".xdmf"));
}

} // namespace

TEST_CASE("md failures: a diverging run stops with exit code 2 and keeps its valid frames",
          "[solvers][md][validation]") {
    const std::filesystem::path out = scratch_path("diverged.h5");
    const CliOutcome o = run_cli("run " + too_large + " --method md --quiet --out " + out.string());
    INFO(o.err);
    CHECK(o.code == 2);
    // "md diverged at step 11 (t = 0.55): grain 0 would move by 31.8 diameters in one step…"
    const double step = number_after(o.err, "diverged at step ");
    const double time = number_after(o.err, "(t = ");
    const double grain = number_after(o.err, "): grain ");
    const double diameters = number_after(o.err, " would move by ");
    REQUIRE(std::isfinite(step));
    REQUIRE(std::isfinite(time));
    REQUIRE(std::isfinite(grain));
    REQUIRE(std::isfinite(diameters));
    const double dt = 0.05;
    // The disks touch at t = 0.45, between steps 9 and 10: the configuration at t = 0.5 (after
    // step 10) is the first in contact, and its force is what step 11 (to t = 0.55) would apply.
    CHECK(step == 11);
    CHECK(time == Approx(step * dt).epsilon(1e-6));
    CHECK(grain >= 0);
    CHECK(grain <= 1);
    CHECK(diameters > 1.0);

    const RunReader reader(out);
    CHECK(reader.status().rfind("failed: ", 0) == 0);
    CHECK(reader.status().find("step 11") != std::string::npos);
    // Frames at t = 0, 0.1, …, 0.5, written before the failing step; each one readable and
    // finite, its positions on the free-flight trajectory. The last one (t = 0.5) is the first
    // configuration in contact: its velocities carry the half kick of the huge contact force, so
    // the kinetic energy of free flight holds for the first five only.
    REQUIRE(reader.frame_count() == 6);
    REQUIRE(reader.series_length() == reader.frame_count());
    const std::vector<double> kinetic = reader.read_series("kinetic_energy");
    for (std::size_t k = 0; k < reader.frame_count(); ++k) {
        INFO("frame " << k);
        const State<2> s = reader.read_state<2>(k);
        CHECK(s.time == Approx(0.1 * static_cast<double>(k)).margin(1e-12));
        REQUIRE(s.size() == 2);
        for (std::size_t i = 0; i < 2; ++i) {
            CHECK(s.position[i].allFinite());
            CHECK(s.velocity[i].allFinite());
            CHECK(std::isfinite(s.angular_velocity[i]));
        }
        CHECK(s.position[0].x() == Approx(-0.95 + s.time).margin(1e-12));
        CHECK(std::isfinite(kinetic[k]));
        if (k < 5) {
            CHECK(kinetic[k] == Approx(std::numbers::pi / 4).epsilon(1e-12)); // 2 × m v²/2
        }
    }
    remove_run(out);
}

TEST_CASE("md failures: a timestep above tau_c/10 is refused with exit code 1 and tau_c/10",
          "[solvers][md][validation]") {
    const CliOutcome o =
        run_cli("run " + too_large + " --method md --quiet --out " +
                scratch_path("refused.h5").string() + " --set md.allow_large_timestep=false");
    INFO(o.err);
    CHECK(o.code == 1);
    CHECK(o.err.find("allow_large_timestep") != std::string::npos);
    // τ_c of two equal disks with e_N = 1: π √(m*/k_n), m* = m/2 = π/8.
    const double tau = std::numbers::pi * std::sqrt(std::numbers::pi / 8 / 1e5);
    CHECK(number_after(o.err, "τ_c/10 = ") == Approx(tau / 10).epsilon(1e-5)); // printed %.6g
    CHECK_FALSE(std::filesystem::exists(scratch_path("refused.h5")));
}

// With the overlap allowed the spring pushes the disks apart: the stored energy k_n h²/2 (h =
// 0.01) becomes kinetic energy, to the integration error of one contact end at τ_c/50 (a kink
// crossing: ±(ω₀Δt)²/8 ≈ 5e-4 of the energy, validation/md/collision); asserted to 0.5 %.
TEST_CASE("md failures: initial overlaps are refused unless allow_initial_overlap = true",
          "[solvers][md][validation]") {
    const std::filesystem::path out = scratch_path("overlap.h5");
    const CliOutcome refused =
        run_cli("run " + overlapping + " --method md --quiet --out " + out.string());
    INFO(refused.err);
    CHECK(refused.code == 1);
    CHECK(refused.err.find("grain 0 and grain 1 by 0.01") != std::string::npos);
    CHECK(refused.err.find("allow_initial_overlap") != std::string::npos);

    const CliOutcome allowed = run_cli("run " + overlapping + " --method md --quiet --out " +
                                       out.string() + " --set md.allow_initial_overlap=true");
    INFO(allowed.err);
    REQUIRE(allowed.code == 0);
    const RunReader reader(out);
    CHECK(reader.status() == "completed");
    const State<2> last = reader.read_state<2>(reader.frame_count() - 1);
    CHECK((last.position[1] - last.position[0]).norm() > 1.0);
    const double stored = 0.5 * 1e5 * 0.01 * 0.01;
    CHECK(relative_error(reader.read_series("kinetic_energy").back(), stored) < 5e-3);
    remove_run(out);
}
