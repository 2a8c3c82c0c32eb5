// validation/boundaries with md: a bed loaded by a rough lid (a rigid body of glued grains) or
// a flat load-controlled wall, through a servo or a mass, and a rough wall at an imposed,
// ramped velocity (validation/boundaries/README.md).
#include "core/run_loop.hpp"
#include "core/scene_reader.hpp"
#include "solvers/md/molecular_dynamics.hpp"

#include <catch2/catch.hpp>

#include <filesystem>
#include <string>

using namespace grains;

namespace {

Scene<2> lid_case(const std::string& name, const std::vector<std::string>& overrides = {}) {
    const auto path = std::filesystem::path(GRAINS_SOURCE_DIR) / "validation/boundaries" / name;
    return std::get<Scene<2>>(read_scene_file(path, overrides));
}

struct LidFinish {
    RunSummary summary;
    State<2> state;
};

LidFinish run_lid(const Scene<2>& scene) {
    MolecularDynamics<2> md(scene);
    RunResult<2> r = run<2>(scene, md, RunOptions{});
    REQUIRE_FALSE(r.summary.failed);
    return {r.summary, r.state};
}

// The bed's columns are 4 linear springs in series (floor, 2 grain–grain, lid) carrying the
// lid's load per column F/10 plus the weight of the grains below each contact: the lid sinks by
// Σ loads / k_n.
double column_compression(double per_column, double grain_weight, double kn) {
    double h = 0.0;
    for (int below = 0; below < 4; ++below) {
        h += (per_column + below * grain_weight) / kn;
    }
    return h;
}

} // namespace

TEST_CASE("md: a rough lid under a constant force comes to rest carrying it", "[md][boundary]") {
    const double weight = 3.14159265358979323846 / 4; // a unit disk of density 1, g = 1
    for (const char* file : {"lid_body_servo_2d.toml", "lid_body_mass_2d.toml"}) {
        INFO(file);
        const LidFinish f = run_lid(lid_case(file));
        // At rest (the kinetic energy has decayed by 20 orders of magnitude: e_N = 0.1), statics
        // holds to the round-off of the forces: the lid's load equals the imposed force, the
        // floor carries the weight of the 30 grains and the lid's force (the lid has no weight).
        CHECK(f.summary.last("kinetic_energy") < 1e-18);
        CHECK(f.summary.last("body_0_force_y") == Approx(10.0).epsilon(1e-8));
        CHECK(std::abs(f.summary.last("body_0_force_x")) < 1e-8);
        CHECK(f.summary.last("wall_0_load") == Approx(30 * weight + 10.0).epsilon(1e-8));
        CHECK(f.summary.last("body_0_displacement_y") ==
              Approx(-column_compression(1.0, weight, 1e4)).epsilon(1e-6));
        CHECK(f.summary.last("body_0_displacement_x") == 0.0);
        // The lid's grains moved as one.
        for (std::size_t i = 30; i < 40; ++i) {
            // Both sums of the same ≈ 8200 drifts, from 3.5 and from 0: apart by round-off.
            CHECK(f.state.position[i].y() ==
                  Approx(3.5 + f.summary.last("body_0_displacement_y")).margin(1e-11));
        }
    }
}

TEST_CASE("md: a flat wall under pressure comes to rest at P A", "[md][boundary]") {
    const double weight = 3.14159265358979323846 / 4;
    for (const char* file : {"lid_wall_servo_2d.toml", "lid_wall_mass_2d.toml"}) {
        INFO(file);
        const LidFinish f = run_lid(lid_case(file));
        CHECK(f.summary.last("kinetic_energy") < 1e-18);
        CHECK(f.summary.last("wall_1_load") == Approx(1.0 * 10.0).epsilon(1e-8));
        CHECK(f.summary.last("wall_0_load") == Approx(30 * weight + 10.0).epsilon(1e-8));
        // The wall (normal −y) moved down: along its normal, by the columns' compression less
        // the lid contact's, which a flat wall shares (its contact is the same spring).
        CHECK(f.summary.last("wall_1_displacement") ==
              Approx(column_compression(1.0, weight, 1e4)).epsilon(1e-6));
    }
}

TEST_CASE("md: a servo below its stability bound is reported", "[md][boundary]") {
    const Scene<2> scene = lid_case("lid_body_servo_2d.toml", {"body.0.servo_gain=50"});
    MolecularDynamics<2> md(scene);
    const RunResult<2> r = run<2>(scene, md, RunOptions{});
    REQUIRE(r.summary.warnings.size() == 1);
    CHECK_THAT(r.summary.warnings[0], Catch::Contains("servo of body 0 is unstable"));
    // It chatters: it does not hold its load at the instants.
    CHECK(std::abs(r.summary.last("body_0_force_y") - 10.0) > 1.0);
}

TEST_CASE("md: a rough wall at an imposed velocity moves by its exact displacement",
          "[md][boundary]") {
    const Scene<2> scene = lid_case("shear_body_2d.toml");
    const LidFinish f = run_lid(scene);
    // velocity_schedule: v_y ramps 0 → −0.02 → 0 over [0, 1] (y = −0.01), v_x ramps 0 → 0.05
    // over [1, 1.5] and holds: x = 0.0125 + 0.025 at t = 2.
    CHECK(f.summary.last("body_0_displacement_x") == Approx(0.0375).epsilon(1e-14));
    CHECK(f.summary.last("body_0_displacement_y") == Approx(-0.01).epsilon(1e-14));
    CHECK(f.summary.last("body_0_velocity_x") == Approx(0.05).epsilon(1e-14));
    CHECK(f.summary.last("body_0_velocity_y") == 0.0);
    // Its grains moved with it, to the round-off of a sum of 4100 steps (each position a sum
    // from its own start: 4100 × ulp(10) ≈ 7e-12 apart at most), and kept their shape.
    double x_min = 1e9, x_max = -1e9;
    for (std::size_t i = 30; i < 40; ++i) {
        const double unwrapped = f.state.position[i].x() + 10.0 * f.state.image[i].x();
        const double expected = 0.5 + static_cast<double>(i - 30) + 0.0375;
        CHECK(unwrapped == Approx(expected).margin(1e-10));
        CHECK(f.state.position[i].y() == Approx(3.49).margin(1e-12));
        x_min = std::min(x_min, unwrapped - expected);
        x_max = std::max(x_max, unwrapped - expected);
    }
    CHECK(x_max - x_min < 1e-10);
    // The work of the rough wall enters md's energy balance (mechanical + elastic + dissipated −
    // boundary work, constant in exact dynamics): it closes to the scheme's first-order error
    // in Δt (halved with the step), about 10⁻³ of the wall's work here.
    const double start = -30 * (3.14159265358979323846 / 4) * (-1.0) * 1.5; // −Σ m g·x at t = 0
    const double drift = f.summary.last("energy_balance") - start;
    Scene<2> finer = scene;
    finer.md.timestep_fraction = 0.01;
    const LidFinish g = run_lid(finer);
    const double finer_drift = g.summary.last("energy_balance") - start;
    CHECK(f.summary.last("boundary_work") > 0.5);
    CHECK(std::abs(drift) < 2e-3 * f.summary.last("boundary_work"));
    CHECK(std::abs(drift / finer_drift) > 1.7);
}

TEST_CASE("md: a body with velocity axes only runs like the same grains fixed", "[md][boundary]") {
    // The lid of shear_body at a constant velocity, as a body and as fixed grains: the body's
    // step velocity is (X(t + Δt) − X(t))/Δt, equal to v up to round-off, so the runs agree to
    // round-off, not bitwise.
    Scene<2> as_body = lid_case("shear_body_2d.toml");
    as_body.bodies[0].velocity = VelocityProgram<2>{};
    as_body.bodies[0].velocity.constant = Vec<2>(0.05, 0.0);
    Scene<2> as_fixed = as_body;
    for (std::size_t i = 30; i < 40; ++i) {
        as_fixed.grains.body[i] = -1;
        as_fixed.grains.fixed[i] = 1;
        as_fixed.initial.velocity[i] = Vec<2>(0.05, 0.0);
    }
    as_fixed.bodies.clear();
    const LidFinish a = run_lid(as_body), b = run_lid(as_fixed);
    for (std::size_t i = 0; i < 40; ++i) {
        CHECK((a.state.position[i] - b.state.position[i]).norm() < 1e-10);
        CHECK((a.state.velocity[i] - b.state.velocity[i]).norm() < 1e-8);
    }
    CHECK(a.summary.last("kinetic_energy") ==
          Approx(b.summary.last("kinetic_energy")).epsilon(1e-8));
}
