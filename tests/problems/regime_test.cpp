// The regime advisor (problems/cli/regime.hpp): I and κ on known inputs, the table's
// boundaries, `grains check` on a plane-shear scene, and the numbers a scene does not define.
#include "core/run_writer.hpp"
#include "core/scene_reader.hpp"
#include "problems/cli/regime.hpp"
#include "problems/compare/compare.hpp"
#include "tests/support/lattice_scenes.hpp"
#include "tests/support/text_file.hpp"

#include <catch2/catch.hpp>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <unistd.h>
#include <vector>

using namespace grains;

namespace {

std::filesystem::path regime_scratch(const std::string& name) {
    const std::filesystem::path dir =
        std::filesystem::temp_directory_path() / ("grains_regime_test_" + std::to_string(getpid()));
    std::filesystem::create_directories(dir);
    return dir / name;
}

const MethodAdvice& advice(const Regime& r, const std::string& method) {
    for (const MethodAdvice& m : r.methods) {
        if (m.method == method) {
            return m;
        }
    }
    FAIL("no advice for " << method);
    return r.methods.front();
}

} // namespace

TEST_CASE("regime: I and κ of a 2D and a 3D plane shear, by hand", "[problems][regime]") {
    RegimeInputs in;
    in.dimension = 2;
    in.mean_mass = 1.0;
    in.mean_diameter = 1.0;
    in.pressure = 100.0;
    in.pressure_source = "wall";
    in.shear_rate = 0.25;
    in.shear_source = "walls";
    in.law = StiffnessLaw::linear;
    in.kn = 1e6;
    in.restitution = 0.1;
    in.friction = 0.4;
    Regime r = classify_regime(in);
    // I = γ̇ √(m/P) = 0.25 × 0.1, κ = K_N/P (2D).
    CHECK(r.inertial_number.value == Approx(0.025).epsilon(1e-14));
    CHECK(r.stiffness_number.value == Approx(1e4).epsilon(1e-14));
    CHECK(r.flow == FlowRegime::dense);
    CHECK(r.shear == ShearRegime::intermediate);
    CHECK(r.rigid == 1);
    CHECK(advice(r, "ed").verdict == "not suited");
    CHECK(advice(r, "cd").verdict == "suited");
    CHECK_THAT(advice(r, "cd").why, Catch::Contains("hidden parameter"));
    CHECK(advice(r, "md").verdict == "suited");

    // 3D, m = 2, d = 0.5, P = 10: I = γ̇ √(m/(P d)) = 0.25 × √0.4; κ = K_N/(P d) = 2e5.
    in.dimension = 3;
    in.mean_mass = 2.0;
    in.mean_diameter = 0.5;
    in.pressure = 10.0;
    r = classify_regime(in);
    CHECK(r.inertial_number.value == Approx(0.25 * std::sqrt(0.4)).epsilon(1e-14));
    CHECK(r.stiffness_number.value == Approx(2e5).epsilon(1e-14));
    // Hertz, E = 7e10, P = 1e4: κ = (E/P)^(2/3) = (7e6)^(2/3) ≈ 36593 (the seed's κ ≈ 37000 of
    // glass beads at 10 kPa, §3.2).
    in.law = StiffnessLaw::hertz;
    in.youngs_modulus = 7e10;
    in.pressure = 1e4;
    r = classify_regime(in);
    CHECK(r.stiffness_number.value == Approx(std::pow(7e6, 2.0 / 3.0)).epsilon(1e-14));
    CHECK(r.stiffness_number.value == Approx(37000).epsilon(0.02));

    // The 2D cohesion number η = γ²/(K_N P) = 4e6/(1e6 × 100) and F_0/(P d).
    in.dimension = 2;
    in.law = StiffnessLaw::linear;
    in.pressure = 100.0;
    in.cohesion = 2000.0;
    in.cohesion_force = 50.0;
    in.mean_diameter = 2.0;
    r = classify_regime(in);
    CHECK(r.cohesion_number.value == Approx(0.04).epsilon(1e-14));
    CHECK(r.cohesion_force_number.value == Approx(0.25).epsilon(1e-14));
    CHECK_THAT(advice(r, "md").why, Catch::Contains("2D cohesion model"));
}

TEST_CASE("regime: the boundaries of the seed's table and of its plane-shear regimes",
          "[problems][regime]") {
    CHECK(flow_regime(0.99e-3) == FlowRegime::quasi_static);
    CHECK(flow_regime(1e-3) == FlowRegime::dense);
    CHECK(flow_regime(0.1) == FlowRegime::dense);
    CHECK(flow_regime(0.1000001) == FlowRegime::collisional);
    CHECK(flow_regime(NAN) == FlowRegime::unknown);
    CHECK(shear_regime(0.0099) == ShearRegime::quasi_static);
    CHECK(shear_regime(0.01) == ShearRegime::intermediate);
    CHECK(shear_regime(0.2) == ShearRegime::intermediate);
    CHECK(shear_regime(0.2000001) == ShearRegime::collisional);

    RegimeInputs in;
    in.mean_mass = 1.0;
    in.mean_diameter = 1.0;
    in.pressure = 1.0;
    in.law = StiffnessLaw::linear;
    in.kn = 1e3; // κ = 10³ exactly: not above the rigid bound
    in.shear_rate = 0.5;
    Regime r = classify_regime(in);
    CHECK(r.flow == FlowRegime::collisional);
    CHECK(r.rigid == 0);
    CHECK(advice(r, "ed").verdict == "suited");
    CHECK(advice(r, "cd").verdict == "not suited");
    CHECK(advice(r, "md").verdict == "suited");
    in.kn = 1.001e3;
    in.shear_rate = 1e-4;
    r = classify_regime(in);
    CHECK(r.rigid == 1);
    CHECK(r.flow == FlowRegime::quasi_static);
    CHECK(advice(r, "ed").verdict == "not suited");
    in.law = StiffnessLaw::none; // rigid grains only
    r = classify_regime(in);
    CHECK(std::isinf(r.stiffness_number.value));
    CHECK(r.rigid == 1);
    CHECK(advice(r, "md").verdict == "cannot run");
}

TEST_CASE("regime: the numbers a scene does not define are not computed, with the reason",
          "[problems][regime]") {
    // Two grains under gravity with no box: no pressure, no shear.
    const AnyScene free_pair = read_scene_text(R"(dimension = 2
duration = 1
output_interval = 0.1
gravity = [0, -1]
[law]
kn = 1e5
[[grain]]
position = [0, 0]
diameter = 1
density = 1
[[grain]]
position = [2, 0]
diameter = 1
density = 1
)",
                                               "pair.toml");
    Regime r = classify_regime(regime_inputs<2>(std::get<Scene<2>>(free_pair)));
    CHECK_FALSE(r.inertial_number.known());
    CHECK_THAT(r.inertial_number.note, Catch::Contains("no shear imposed"));
    CHECK_FALSE(r.stiffness_number.known());
    CHECK_THAT(r.stiffness_number.note, Catch::Contains("no pressure imposed"));
    CHECK(r.flow == FlowRegime::unknown);
    CHECK(r.rigid == -1);
    CHECK(advice(r, "ed").verdict == "depends on I");

    // The plane shear with its top wall at rest: P and κ, but no I.
    const std::vector<std::string> at_rest{"wall.1.velocity=[0.0, 0.0]"};
    const AnyScene still = read_scene_text(test::plane_shear_scene(0.01), "shear.toml", at_rest);
    const RegimeInputs in = regime_inputs<2>(std::get<Scene<2>>(still));
    CHECK(in.pressure == 100.0);
    r = classify_regime(in);
    CHECK(r.stiffness_number.value == Approx(1e4).epsilon(1e-14));
    CHECK_FALSE(r.inertial_number.known());
    CHECK_THAT(r.inertial_number.note, Catch::Contains("do not slide past each other"));
}

TEST_CASE("regime: P and γ̇ from a Lees–Edwards cell at imposed stress, and from a pile's weight",
          "[problems][regime]") {
    // Spheres of d = 1 and ρ = 6/π (m = 1); σ* = 10 on every axis, γ̇ = 0.5:
    // I = 0.5 √(1/(10 × 1)) ≈ 0.158 (the table's collisional row, §4.2.1's intermediate one),
    // κ = K_N/(P d) = 10⁴.
    const AnyScene cell = read_scene_text(R"(dimension = 3
duration = 1
output_interval = 0.1
[law]
kn = 1e5
[cell]
lower = [0, 0, 0]
upper = [4, 4, 4]
control = ["stress", "stress", "stress"]
stress = [10, 10, 10]
stress_viscosity = 1
shear_rate = 0.5
[[grain]]
position = [1, 1, 1]
diameter = 1
density = 1.909859317102744
)",
                                          "cell.toml");
    const RegimeInputs in = regime_inputs<3>(std::get<Scene<3>>(cell));
    CHECK(in.pressure == 10.0);
    CHECK(in.shear_rate == 0.5);
    CHECK(in.mean_mass == Approx(1.0).epsilon(1e-15));
    Regime r = classify_regime(in);
    CHECK(r.inertial_number.value == Approx(0.5 / std::sqrt(10.0)).epsilon(1e-14));
    CHECK(r.stiffness_number.value == Approx(1e4).epsilon(1e-14));
    CHECK(r.flow == FlowRegime::collisional);
    CHECK(r.shear == ShearRegime::intermediate);
    CHECK(advice(r, "ed").verdict == "suited");

    // The validation pile: 48 disks between walls at x = 0 and x = 8 under g = 9.81, no box:
    // P = (Σ m) g / (2 × 8), half the weight over the width (the mean over the depth).
    const AnyScene pile =
        read_scene_file(std::filesystem::path(GRAINS_SOURCE_DIR) / "validation/cross/pile_2d.toml");
    const Scene<2>& scene = std::get<Scene<2>>(pile);
    double mass = 0.0;
    for (double m : scene.grains.mass) {
        mass += m;
    }
    const RegimeInputs weight = regime_inputs<2>(scene);
    CHECK(weight.pressure == Approx(mass * 9.81 / 16.0).epsilon(1e-14));
    CHECK_THAT(weight.pressure_source, Catch::Contains("walls facing each other"));
    CHECK_FALSE(std::isfinite(weight.shear_rate));
}

TEST_CASE("grains check prints the regime table of a plane-shear scene", "[problems][regime]") {
    const std::filesystem::path scene = regime_scratch("plane_shear.toml");
    std::ofstream(scene) << test::plane_shear_scene(0.01);
    const std::filesystem::path out = regime_scratch("check.txt");
    const std::string line =
        std::string(GRAINS_CLI) + " check " + scene.string() + " >" + out.string() + " 2>&1";
    REQUIRE(std::system(line.c_str()) == 0);
    const std::string report = test::read_text(out);
    INFO(report);
    // γ̇ = 2/8 from the walls, P = 100 from the servo wall, m = 1: I = 0.025, κ = 10⁴.
    CHECK_THAT(report, Catch::Contains("regime (the seed's table"));
    CHECK_THAT(report, Catch::Contains("I                       0.025   (γ̇ √(m/P); γ̇ = 0.25"));
    CHECK_THAT(report, Catch::Contains("κ                       10000   (K_N/P"));
    CHECK_THAT(report, Catch::Contains("wall 0 and wall 1: |ΔV| = 2 over the gap 8"));
    CHECK_THAT(report, Catch::Contains("dense flow (10⁻³ ≤ I ≤ 0.1)"));
    CHECK_THAT(report, Catch::Contains("intermediate (0.01 ≤ I ≤ 0.2)"));
    CHECK_THAT(report, Catch::Contains("rigid limit"));
    CHECK_THAT(report, Catch::Contains("not suited: it cannot hold lasting contacts"));
    std::filesystem::remove_all(regime_scratch("").parent_path());
}

TEST_CASE("regime: the measured I and κ of a run are the means of its series",
          "[problems][regime]") {
    // A run file with the measurements' series written by hand: P alternating 40 and 60
    // (mean 50), I constant 0.03.
    const AnyScene any = read_scene_text(test::plane_shear_scene(0.01), "shear.toml");
    const Scene<2>& scene = std::get<Scene<2>>(any);
    const std::filesystem::path file = regime_scratch("measured.h5");
    {
        RunWriter<2> writer(file, scene, "md", {"pressure", "inertial_number"});
        for (int k = 0; k < 128; ++k) {
            const double row[2] = {k % 2 == 0 ? 40.0 : 60.0, 0.03};
            writer.append_series(0.01 * k, row);
        }
        writer.finish("completed");
    }
    const MeasuredRegime m = measured_regime(any, file);
    REQUIRE(m.inertial_number);
    CHECK(m.inertial_number->mean == Approx(0.03).epsilon(1e-14));
    REQUIRE(m.pressure);
    CHECK(m.pressure->mean == Approx(50.0).epsilon(1e-14));
    // κ = K_N/P̄ = 10⁶/50, its error K_N se/P̄² to first order.
    CHECK(m.stiffness_number == Approx(2e4).epsilon(1e-14));
    CHECK(m.stiffness_error ==
          Approx(2e4 * m.pressure->standard_error / (50.0 + m.pressure->standard_error))
              .epsilon(1e-9));

    // A run without these series: nothing measured.
    const std::filesystem::path bare = regime_scratch("bare.h5");
    {
        RunWriter<2> writer(bare, scene, "md", {"kinetic_energy"});
        const double row[1] = {1.0};
        writer.append_series(0.0, row);
        writer.finish("completed");
    }
    const MeasuredRegime none = measured_regime(any, bare);
    CHECK_FALSE(none.inertial_number);
    CHECK_FALSE(none.pressure);
    CHECK(std::isnan(none.stiffness_number));
    std::filesystem::remove_all(regime_scratch("").parent_path());
}
