// cd's energy balance (docs/theory/cd.md, "Energy balance"): the loss of a head-on collision of
// two disks against the analytic one, and the balance E_k + E_g + D − W of a frictional pile
// settling under gravity on a moving rough floor under a servo lid, for θ = ½ and θ = 1, with
// the θ-scheme's numerical dissipation against its closed form. The sheared periodic cell's
// balance is in lees_edwards_test.cpp.
#include "tests/solvers/cd/cd_validation_support.hpp"

#include <cmath>
#include <limits>
#include <random>

using namespace grains;
using namespace grains::cd_validation;

namespace {

namespace cd_energy {

constexpr double eps = std::numeric_limits<double>::epsilon();

Scene<2> empty_scene(double duration, double theta) {
    Scene<2> s;
    s.duration = duration;
    s.output_interval = 0.05;
    s.law.friction = 0.5;
    s.law.restitution = 0.0;
    s.cd.timestep = 1e-3;
    s.cd.theta = theta;
    s.cd.tolerance = 1e-10;
    s.cd.max_iterations = 100000;
    return s;
}

void add_energy_wall(Scene<2>& s, const Wall<2>& w) {
    s.walls.push_back(w);
    s.initial.wall_point.push_back(w.point);
    s.initial.wall_velocity.push_back(w.velocity);
    s.initial.wall_force.push_back(Vec<2>::Zero());
}

Wall<2> plane(const Vec<2>& point, const Vec<2>& normal) {
    Wall<2> w;
    w.point = point;
    w.normal = normal;
    return w;
}

// 20 disks of diameters in [0.9, 1.1] at rest on a 5 × 4 lattice of spacing 1.2 (seeded), above
// a row of 13 fixed unit disks at y = 0.5 from x = −2.5 to 9.5 sliding along x at 0.2,
// under a lid at y = 6 on a servo (P = 2 over A = 6, g_p = 20: it comes down at 0.6 until it
// touches). g = −10 along y, μ = 0.5, e = 0.
Scene<2> pile_under_lid(double theta) {
    Scene<2> s = empty_scene(0.6, theta);
    // The balance does not depend on the solver's convergence: a loose tolerance is enough.
    s.cd.tolerance = 1e-4;
    s.cd.max_iterations = 200;
    s.gravity = Vec<2>(0.0, -10.0);
    Wall<2> lid = plane(Vec<2>(0.0, 6.0), Vec<2>(0.0, -1.0));
    lid.pressure = 2.0;
    lid.area = 6.0;
    lid.servo_gain = 20.0;
    add_energy_wall(s, lid);
    for (int k = -3; k < 10; ++k) {
        add_grain<2>(s, Vec<2>(k + 0.5, 0.5), Vec<2>(0.2, 0.0), 1.0, 1.0, 0.0,
                     identity_orientation<2>(), true);
    }
    std::mt19937_64 rng(5);
    std::uniform_real_distribution<double> size(0.9, 1.1);
    for (int j = 0; j < 4; ++j) {
        for (int i = 0; i < 5; ++i) {
            add_grain<2>(s, Vec<2>(0.6 + 1.2 * i, 1.7 + 1.2 * j), Vec<2>::Zero(), size(rng), 1.0);
        }
    }
    return s;
}

} // namespace cd_energy

} // namespace

TEST_CASE("cd: a head-on collision of two disks dissipates the analytic loss, whatever θ",
          "[cd][energy]") {
    // Disks of diameters 1 and 1.4 (density 1) approaching at w = 3, no gravity: the step that
    // activates the contact gives u⁺_N = −e_N u⁻_N (one closed-form local solve), so the loss is
    // ½ m* w² (1 − e_N²) to round-off (m* the reduced mass), for θ = ½ and θ = 1 alike (θ moves
    // the positions, not the velocities). The balance E_k + D is the initial E_k to round-off of a
    // few terms of size E_k; W and the numerical dissipation are zero.
    const double e = GENERATE(0.0, 0.5);
    const double theta = GENERATE(0.5, 1.0);
    Scene<2> s = cd_energy::empty_scene(0.2, theta);
    s.law.friction = 0.0;
    s.law.restitution = e;
    s.output_interval = 0.01;
    add_grain<2>(s, Vec<2>(0.0, 0.0), Vec<2>(1.5, 0.0), 1.0, 1.0);
    add_grain<2>(s, Vec<2>(1.45, 0.0), Vec<2>(-1.5, 0.0), 1.4, 1.0);
    const double m0 = s.grains.mass[0], m1 = s.grains.mass[1], w = 3.0;
    const double reduced = m0 * m1 / (m0 + m1);
    ContactDynamics<2> cd(s);
    State<2> state = s.initial;
    cd.start(state);
    const double before = kinetic_energy<2>(s, state);
    const double balance = cd_series(cd, "energy_balance");
    cd.advance(state, s.duration);
    const double dissipated = cd_series(cd, "dissipated_energy");
    const double expected = 0.5 * reduced * w * w * (1.0 - e * e);
    INFO("e_N " << e << ", θ " << theta << ": D = " << dissipated << ", analytic " << expected);
    REQUIRE(state.velocity[0].x() < 1.5); // they collided
    CHECK(std::abs(dissipated - expected) < 64.0 * cd_energy::eps * before);
    CHECK(std::abs(cd_series(cd, "energy_balance") - balance) < 64.0 * cd_energy::eps * before);
    CHECK(std::abs(kinetic_energy<2>(s, state) + dissipated - before) <
          64.0 * cd_energy::eps * before);
    CHECK(cd_series(cd, "boundary_work") == 0.0);
    CHECK(cd_series(cd, "numerical_dissipation") == 0.0);
}

TEST_CASE("cd: a frictional pile settling on a moving rough floor under a servo lid keeps its "
          "energy balance",
          "[cd][energy][boundary]") {
    // 20 disks falling onto a floor of fixed disks that slides along x, and squeezed by a servo
    // lid (cd_energy::pile_under_lid): the floor's friction and the lid do work on the grains
    // (W), the contacts dissipate (D), gravity lowers E_g. E_k + E_g + D − W is constant at every
    // frame: it is an identity of the step's velocities (docs/theory/cd.md, "Energy balance"),
    // its error the round-off of the per-step sums, ~30 contact terms and 20 grains' E_g
    // (m g y ≈ 40) rounded at ε: allowed 10⁻¹³ of the scale |E_g| + D + |W| (450 ε over the 600
    // steps; measured 10 ε). With θ = 1 the numerical dissipation telescopes to
    // (θ − ½) Δt Σ m g·(v − v_0) over the free grains: checked to the same round-off.
    const double theta = GENERATE(0.5, 1.0);
    const Scene<2> s = cd_energy::pile_under_lid(theta);
    ContactDynamics<2> cd(s);
    State<2> state = s.initial;
    cd.start(state);
    const double start = cd_series(cd, "energy_balance");
    double worst = 0.0, worst_numerical = 0.0, scale = 0.0;
    for (int k = 1; k * s.output_interval <= s.duration + 1e-9; ++k) {
        cd.advance(state, k * s.output_interval);
        const double gravitational = mechanical_energy<2>(s, state) - kinetic_energy<2>(s, state);
        const double dissipated = cd_series(cd, "dissipated_energy");
        const double work = cd_series(cd, "boundary_work");
        scale = std::max(scale, std::abs(gravitational) + dissipated + std::abs(work));
        worst = std::max(worst, std::abs(cd_series(cd, "energy_balance") - start));
        double telescoped = 0.0;
        for (std::size_t i = 0; i < state.size(); ++i) {
            if (!s.grains.fixed[i]) {
                telescoped +=
                    s.grains.mass[i] * s.gravity.dot(state.velocity[i] - s.initial.velocity[i]);
            }
        }
        telescoped *= (theta - 0.5) * s.cd.timestep;
        worst_numerical = std::max(worst_numerical,
                                   std::abs(cd_series(cd, "numerical_dissipation") - telescoped));
    }
    const double dissipated = cd_series(cd, "dissipated_energy");
    const double work = cd_series(cd, "boundary_work");
    INFO("θ " << theta << ": balance moved by " << worst << " of " << scale << ", D " << dissipated
              << ", W " << work << ", numerical " << cd_series(cd, "numerical_dissipation")
              << " (off by " << worst_numerical << ")");
    CHECK(worst < 1e-13 * scale);
    CHECK(worst_numerical < 1e-13 * scale);
    CHECK(dissipated > 0.0);
    CHECK(work > 0.05);                   // the lid and the floor do work (measured 0.10 and 0.13)
    CHECK(state.wall_point[0].y() < 5.9); // the lid came down
}
