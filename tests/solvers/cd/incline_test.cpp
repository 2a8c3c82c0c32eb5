// validation/cd/incline: a grain on an incline (a flat wall under a tilted gravity, or a tilted
// wall under a vertical one), against rigid-body mechanics with Coulomb friction
// (validation/cd/README.md): rolling without slip at a = g sin θ / (1 + I/(m R²)) when
// tan θ < μ (1 + m R²/I), sliding at a = g (sin θ − μ cos θ) otherwise.
//
// Why exact. The grain rests on the plane (gap 0) with no normal velocity; every step the
// contact is active and its problem has the exact solution of the continuous one over Δt: the
// normal percussion m g cos θ Δt, and the tangential one either the sticking value (contact
// point velocity 0 after the step: the rolling acceleration) or μ r_N against the slip. So
// every step's velocity change is a Δt to round-off, from the first step on, and the θ = ½
// update of a constant acceleration is exact too (x = ½ a t²). The single contact is solved in
// closed form (2D; 3D sticking) or by the local Newton to 1e-14 (3D sliding), within the
// solver's tolerance 1e-10: asserted, per step, |Δv/Δt − a| ≤ 1e-10 g, and the position after
// 10³ steps within 1e-10 of ½ a t²; measured ≈ 1e-15.
#include "tests/solvers/cd/cd_validation_support.hpp"

#include <cmath>
#include <cstdio>
#include <numbers>

using namespace grains;
using namespace grains::cd_validation;

namespace {

const double theta = std::numbers::pi / 6; // the scenes' incline, 30°

// A number as an override value that reads back to the same double.
std::string exact(double x) {
    char buffer[32];
    std::snprintf(buffer, sizeof buffer, "%.17g", x);
    return buffer;
}

template <int D>
constexpr double inertia_ratio() { // I/(m R²)
    return D == 2 ? 0.5 : 0.4;
}

template <int D>
void check_incline(const std::string& file, double mu) {
    const Scene<D> scene = load<D>(file, {"law.friction=" + exact(mu)});
    const double friction = scene.law.friction;
    REQUIRE(friction == mu);
    const double g = scene.gravity.norm(), k = inertia_ratio<D>();
    const bool rolls = std::tan(theta) < friction * (1.0 + 1.0 / k);
    const double expected = rolls ? g * std::sin(theta) / (1.0 + k)
                                  : g * (std::sin(theta) - friction * std::cos(theta));
    const Vec<D> n = scene.walls[0].normal;
    const Vec<D> downhill = (scene.gravity - scene.gravity.dot(n) * n).normalized();
    const double R = 0.5 * scene.grains.diameter[0];
    ContactDynamics<D> cd(scene);
    State<D> s = scene.initial;
    cd.start(s);
    EnergyWatch<D> watch(scene, cd, s);
    const double dt = cd.timestep();
    double worst_acceleration = 0.0, worst_normal = 0.0, worst_slip = 0.0;
    auto slip = [&] {
        return (s.velocity[0] + cross(s.angular_velocity[0], Vec<D>(-R * n))).dot(downhill);
    };
    while (s.time < scene.duration - 0.5 * dt) {
        const Vec<D> v = s.velocity[0];
        const double slip_before = slip();
        watch.step();
        const double a = (s.velocity[0] - v).dot(downhill) / dt;
        worst_acceleration = std::max(worst_acceleration, std::abs(a - expected));
        worst_normal = std::max(worst_normal, std::abs(s.velocity[0].dot(n)));
        // Rolling: the contact point stays at rest. Sliding: its velocity grows at
        // g sin θ − μ g cos θ (1 + m R²/I).
        const double slip_rate =
            rolls ? 0.0 : g * (std::sin(theta) - friction * std::cos(theta) * (1.0 + 1.0 / k));
        worst_slip = std::max(worst_slip, std::abs((slip() - slip_before) / dt - slip_rate));
        CHECK(cd.last_solve().converged);
    }
    const double t = s.time;
    const double travelled = (s.position[0] - scene.initial.position[0]).dot(downhill);
    INFO(file << ", μ = " << friction << (rolls ? ": rolling" : ": sliding") << " at " << expected
              << "; worst acceleration error " << worst_acceleration << ", normal velocity "
              << worst_normal << ", slip-rate error " << worst_slip << "; distance " << travelled
              << " against " << 0.5 * expected * t * t);
    CHECK(worst_acceleration <= 1e-10 * g);
    CHECK(worst_slip <= 1e-10 * g);
    CHECK(worst_normal <= 1e-10 * g * dt);
    CHECK(std::abs(travelled - 0.5 * expected * t * t) <= 1e-10 * expected * t * t);
    CHECK(watch.rises() == 0);
}

template <int D>
void check_both(double friction) {
    check_incline<D>(D == 2 ? "incline/incline_2d.toml" : "incline/incline_3d.toml", friction);
    check_incline<D>(D == 2 ? "incline/tilted_2d.toml" : "incline/tilted_3d.toml", friction);
}

} // namespace

TEST_CASE("cd incline: rolling without slip when tan theta < mu (1 + m R^2 / I)",
          "[solvers][cd][validation]") {
    // Well inside, and 10 % inside the rolling condition.
    check_both<2>(0.5);
    check_both<3>(0.5);
    check_both<2>(std::tan(theta) / (0.9 * 3.0));
    check_both<3>(std::tan(theta) / (0.9 * 3.5));
}

TEST_CASE("cd incline: sliding with g (sin theta - mu cos theta) otherwise",
          "[solvers][cd][validation]") {
    check_both<2>(0.1);
    check_both<3>(0.1);
    check_both<2>(std::tan(theta) / (1.1 * 3.0));
    check_both<3>(std::tan(theta) / (1.1 * 3.5));
    check_both<2>(0.0);
    check_both<3>(0.0);
}
