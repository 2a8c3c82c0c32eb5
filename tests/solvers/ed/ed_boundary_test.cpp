// ed's driven boundary (docs/theory/ed.md, "Driven boundaries") on real runs:
//   - a massive wall under pressure and one grain between it and a floor: the wall flies the
//     exact parabola between collisions, compared with an independent closed-form event chain;
//     its load is the momentum balance of the wall;
//   - a piston (massive wall under P A) on an elastic gas: the gas pressure measured on the
//     fixed floor balances P, and the equation of state at the piston's mean position gives P,
//     within the statistical error estimated from block means;
//   - rigid bodies of imposed velocity (constant, piecewise linear): the displacement is the
//     imposed one, the grains stay rigidly together, the loads are the gas's momentum balance,
//     the torque is r × P;
//   - refusals: servo axes, massive bodies.
#include "core/errors.hpp"
#include "solvers/ed/event_driven.hpp"
#include "solvers/registry.hpp"
#include "tests/support/unwrapped.hpp"

#include <catch2/catch.hpp>

#include <array>
#include <cmath>
#include <numbers>
#include <random>

using namespace grains;

using grains::test::unwrapped;

namespace {

// Series columns of ed (EventDriven::series_names).
constexpr std::size_t boundary_work_column = 7;
constexpr std::size_t energy_balance_column = 8;

double series(const EventDriven<2>& ed, std::size_t column) {
    std::vector<double> row(ed.series_names().size());
    ed.series_values(row);
    return row[column];
}

// A floor (y = 0, normal +y, fixed) and a massive lid at y = height (normal −y) under pressure
// P on a periodic width: F_ext = P A along −y.
Scene<2> floor_and_lid(double width, double height, double pressure, double mass) {
    Scene<2> s;
    s.box.defined = true;
    s.box.lower = Vec<2>(0.0, 0.0);
    s.box.upper = Vec<2>(width, height);
    s.box.periodic = {true, false};
    Wall<2> floor;
    floor.point = Vec<2>(0.0, 0.0);
    floor.normal = Vec<2>(0.0, 1.0);
    Wall<2> lid;
    lid.point = Vec<2>(0.0, height);
    lid.normal = Vec<2>(0.0, -1.0);
    lid.pressure = pressure;
    lid.area = width;
    lid.mass = mass;
    s.walls = {floor, lid};
    s.initial.wall_point = {floor.point, lid.point};
    s.initial.wall_velocity = {Vec<2>::Zero(), Vec<2>::Zero()};
    s.initial.wall_force = {Vec<2>::Zero(), Vec<2>::Zero()};
    s.law.restitution = 1.0;
    s.law.tangential_restitution = -1.0;
    s.ed.frame_collisions = 0;
    return s;
}

// The next contact time of a grain (top y + r, velocity v) with the lid (Y, V, accelerating at
// −a): the positive root of a τ²/2 + (v − V) τ − h = 0, h = Y − y − r ≥ 0, in the form that
// does not cancel.
double lid_contact(double h, double b, double a) {
    const double root = std::sqrt(b * b + 2.0 * a * h);
    return b >= 0.0 ? 2.0 * h / (b + root) : (root - b) / a;
}

} // namespace

TEST_CASE("a massive wall under pressure flies the exact parabola between collisions",
          "[ed][boundary]") {
    const double width = 4.0, height = 5.0, P = 0.75, M = 3.0;
    Scene<2> s = floor_and_lid(width, height, P, M);
    s.duration = 80.0;
    s.output_interval = 0.25;
    add_grain<2>(s, Vec<2>(1.0, 2.0), Vec<2>(0.0, 1.7), 1.0, 1.0);
    const double m = s.grains.mass[0], r = 0.5, a = P * width / M;

    EventDriven<2> ed(s);
    State<2> st = s.initial;
    ed.start(st);
    const double work0 = series(ed, energy_balance_column);

    // The independent chain of events: the grain (y, v), the lid (Y, V) at time t.
    double t = 0.0, y = 2.0, v = 1.7, Y = height, V = 0.0;
    int collisions = 0;
    double worst_position = 0.0, worst_velocity = 0.0, worst_load = 0.0, worst_energy = 0.0;
    double previous_V = 0.0;
    for (double out = s.output_interval; out <= s.duration + 1e-12; out += s.output_interval) {
        for (;;) {
            const double to_floor = v < 0.0 ? (y - r) / -v : std::numeric_limits<double>::max();
            const double to_lid = lid_contact(Y - y - r, v - V, a);
            const double dt = std::min(to_floor, to_lid);
            if (t + dt > out) {
                break;
            }
            y += v * dt;
            Y += V * dt - 0.5 * a * dt * dt;
            V -= a * dt;
            t += dt;
            if (to_floor < to_lid) {
                v = -v;
            } else {
                // Elastic head-on collision of masses m and M.
                const double v1 = ((m - M) * v + 2.0 * M * V) / (m + M);
                V = ((M - m) * V + 2.0 * m * v) / (m + M);
                v = v1;
            }
            ++collisions;
        }
        const double tau = out - t;
        const double lid_y = Y + V * tau - 0.5 * a * tau * tau;
        const double lid_v = V - a * tau;
        ed.advance(st, out);
        worst_position = std::max({worst_position, std::abs(st.wall_point[1].y() - lid_y),
                                   std::abs(st.position[0].y() - (y + v * tau))});
        worst_velocity = std::max({worst_velocity, std::abs(st.wall_velocity[1].y() - lid_v),
                                   std::abs(st.velocity[0].y() - v)});
        // The lid's momentum balance over the interval: M ΔV = −P A Δt + Σ P_y (the load).
        const double impulses =
            M * (st.wall_velocity[1].y() - previous_V) + P * width * s.output_interval;
        worst_load =
            std::max(worst_load, std::abs(st.wall_force[1].y() * s.output_interval - impulses));
        previous_V = st.wall_velocity[1].y();
        // E_k + 𝒟 − 𝒲 constant, and 𝒲 is the lid's loss of ½ M V² + P A Y (the floor does none).
        worst_energy = std::max(worst_energy, std::abs(series(ed, energy_balance_column) - work0));
        const double lid_energy = 0.5 * M * lid_v * lid_v + P * width * lid_y;
        const double lid_energy0 = P * width * height;
        CHECK(series(ed, boundary_work_column) == Approx(lid_energy0 - lid_energy).margin(1e-12));
    }
    INFO(collisions << " collisions; worst |Δx| " << worst_position << ", |Δv| " << worst_velocity
                    << ", load " << worst_load << ", energy " << worst_energy);
    CHECK(collisions > 80);
    CHECK(ed.engine().counts().wall_collisions == static_cast<std::uint64_t>(collisions));
    // Both chains root the same quadratics with differently rounded formulas; the lid's orbit
    // is stable, so the difference stays a few hundred ulp of the coordinates (≈ 5) and speeds
    // (≈ 2) after a hundred collisions.
    CHECK(worst_position < 1e-12);
    CHECK(worst_velocity < 1e-12);
    CHECK(worst_load < 1e-12);
    CHECK(worst_energy < 1e-12);
}

namespace {

// Henderson's compressibility factor of hard disks, Z = P/(n T) = (1 + φ²/8)/(1 − φ)²
// (tests/solvers/ed/ed_gas_test.cpp checks ed against it in periodic boxes).
double henderson(double phi) {
    return (1.0 + phi * phi / 8.0) / ((1.0 - phi) * (1.0 - phi));
}

// Block means of a series: the statistical error of its mean is the spread of the block means
// over √(blocks) when blocks are longer than its correlation time.
struct BlockMean {
    double mean = 0.0;
    double error = 0.0;
};

BlockMean block_mean(const std::vector<double>& x, std::size_t blocks) {
    const std::size_t per = x.size() / blocks;
    std::vector<double> means(blocks, 0.0);
    for (std::size_t b = 0; b < blocks; ++b) {
        for (std::size_t k = 0; k < per; ++k) {
            means[b] += x[b * per + k] / static_cast<double>(per);
        }
    }
    BlockMean out;
    for (double m : means) {
        out.mean += m / static_cast<double>(blocks);
    }
    double var = 0.0;
    for (double m : means) {
        var += (m - out.mean) * (m - out.mean) / static_cast<double>(blocks - 1);
    }
    out.error = std::sqrt(var / static_cast<double>(blocks));
    return out;
}

} // namespace

TEST_CASE("a piston on an elastic gas comes to the position where the gas pressure is P",
          "[ed][boundary]") {
    // N elastic smooth disks (d = 1, m = 1, T₀ = 1) between a fixed floor and a massive lid, on
    // a periodic width: φ₀ = 0.1 and P = n₀ T₀ Z(φ₀), so that the lid starts near its mean.
    const std::size_t N = 200;
    const double width = 20.0, d = 1.0, density = 4.0 / std::numbers::pi;
    const double phi0 = 0.1;
    const double height0 = static_cast<double>(N) * std::numbers::pi * d * d / 4.0 / phi0 / width;
    const double P = static_cast<double>(N) / (width * (height0 - d)) * henderson(phi0);
    const double M = 20.0;
    Scene<2> s = floor_and_lid(width, height0, P, M);
    s.duration = 12000.0;
    s.output_interval = 10.0;
    std::mt19937_64 rng(7);
    std::normal_distribution<double> gauss(0.0, 1.0);
    const std::size_t columns = 10, rows = N / columns;
    const double dy = (height0 - 2.0 * d) / static_cast<double>(rows);
    for (std::size_t k = 0; k < N; ++k) {
        const Vec<2> x((static_cast<double>(k % columns) + 0.5) * width / columns,
                       d + (static_cast<double>(k / columns) + 0.5) * dy);
        add_grain<2>(s, x, Vec<2>(gauss(rng), gauss(rng)), d, density);
    }
    REQUIRE(s.grains.mass[0] == Approx(1.0));

    EventDriven<2> ed(s);
    State<2> st = s.initial;
    ed.start(st);
    const double balance0 = series(ed, energy_balance_column);
    // Equilibration: the lid's oscillation (period 2π √(M Y/(2 P A)) ≈ 100) damps in a few
    // periods; 2000 time units are 20 of them.
    const double settle = 2000.0;
    std::vector<double> floor_pressure, eos_pressure, lid_y;
    double worst_balance = 0.0, worst_total = 0.0;
    double total0 = 0.0;
    for (double t = s.output_interval; t <= s.duration + 1e-9; t += s.output_interval) {
        ed.advance(st, t);
        double kinetic = 0.0;
        for (std::size_t i = 0; i < N; ++i) {
            kinetic += 0.5 * s.grains.mass[i] * st.velocity[i].squaredNorm();
        }
        // E_gas + ½ M V² + P A Y: conserved by elastic collisions and the lid's flight.
        const double total = kinetic + 0.5 * M * st.wall_velocity[1].squaredNorm() +
                             P * width * st.wall_point[1].y();
        if (total0 == 0.0) {
            total0 = total;
        }
        worst_total = std::max(worst_total, std::abs(total - total0) / total0);
        worst_balance = std::max(worst_balance,
                                 std::abs(series(ed, energy_balance_column) - balance0) / total0);
        if (t <= settle) {
            continue;
        }
        const double Y = st.wall_point[1].y();
        const double T = kinetic / static_cast<double>(N); // 2D: E_k = N T
        // The floor's load over the interval (compression positive) per unit length.
        floor_pressure.push_back(-st.wall_force[0].dot(s.walls[0].normal) / width);
        // The centres move in a strip of height Y − d; the bulk φ is that of the strip.
        const double n = static_cast<double>(N) / (width * (Y - d));
        const double phi = n * std::numbers::pi * d * d / 4.0;
        eos_pressure.push_back(n * T * henderson(phi));
        lid_y.push_back(Y);
    }
    const BlockMean floor = block_mean(floor_pressure, 20);
    const BlockMean eos = block_mean(eos_pressure, 20);
    const BlockMean position = block_mean(lid_y, 20);
    INFO("P = " << P << ": floor " << floor.mean << " ± " << floor.error << ", EOS at the lid's "
                << "position " << eos.mean << " ± " << eos.error << "; lid at " << position.mean
                << " ± " << position.error << " (started at " << height0 << "); "
                << ed.engine().counts().collisions << " collisions, "
                << ed.engine().counts().wall_collisions << " with walls; energy drift "
                << worst_total << ", balance " << worst_balance);
    // Momentum: the floor carries what the lid carries, P on average.
    CHECK(std::abs(floor.mean - P) < 4.0 * floor.error);
    // The equation of state at the lid's position: statistical error plus Henderson's own
    // accuracy at φ = 0.1 (10⁻³) and the density's layers at the walls (O(φ d/Y) ≈ 10⁻³).
    CHECK(std::abs(eos.mean - P) < 4.0 * eos.error + 3e-3 * P);
    CHECK(ed.engine().counts().wall_collisions > 10000);
    // Elastic: 10⁶ collisions with one rounding each, a random walk far below 10⁻¹¹.
    CHECK(worst_total < 1e-11);
    CHECK(worst_balance < 1e-11);
}

TEST_CASE("a rigid body of imposed piecewise-linear velocity in a gas", "[ed][boundary]") {
    // Three glued grains in a row follow v(t) through (0, 0), (1, (2, 0)), (2, (2, 1)),
    // (3, (−1, 0)), then constant, through a gas of 60 disks in a periodic box; both neighbour
    // modes.
    for (const bool lists : {false, true}) {
        Scene<2> s;
        s.box.defined = true;
        s.box.lower = Vec<2>(0.0, 0.0);
        s.box.upper = Vec<2>(16.0, 16.0);
        s.box.periodic = {true, true};
        s.duration = 6.0;
        s.output_interval = 0.125;
        s.law.restitution = 0.9;
        s.law.friction = 0.3;
        s.law.tangential_restitution = 0.2;
        s.ed.neighbours = lists ? EdNeighbours::lists : EdNeighbours::cells;
        s.ed.frame_collisions = 0;
        for (int k = 0; k < 3; ++k) {
            add_grain<2>(s, Vec<2>(6.0 + 1.25 * k, 8.0), Vec<2>::Zero(), 1.0, 1.0);
            s.grains.body[static_cast<std::size_t>(k)] = 0;
        }
        Body<2> body;
        body.velocity.time = {0.0, 1.0, 2.0, 3.0};
        body.velocity.value = {Vec<2>(0.0, 0.0), Vec<2>(2.0, 0.0), Vec<2>(2.0, 1.0),
                               Vec<2>(-1.0, 0.0)};
        add_body<2>(s, body);
        std::mt19937_64 rng(11);
        std::uniform_real_distribution<double> u(-1.0, 1.0);
        for (int k = 0; k < 60; ++k) {
            const Vec<2> x(0.5 + 2.0 * (k % 8), 1.0 + 2.0 * (k / 8)); // clear of the body at y = 8
            add_grain<2>(s, x, Vec<2>(3.0 * u(rng), 3.0 * u(rng)), 0.8, 1.0);
        }
        EventDriven<2> ed(s);
        State<2> st = s.initial;
        ed.start(st);
        const double balance0 = series(ed, energy_balance_column);
        Vec<2> gas_momentum0 = Vec<2>::Zero();
        for (std::size_t i = 3; i < s.grain_count(); ++i) {
            gas_momentum0 += s.grains.mass[i] * st.velocity[i];
        }
        double worst_x = 0.0, worst_v = 0.0, worst_rigid = 0.0, worst_load = 0.0;
        double worst_balance = 0.0;
        for (double t = s.output_interval; t <= s.duration + 1e-12; t += s.output_interval) {
            ed.advance(st, t);
            const Vec<2> imposed = body.velocity.displacement(t);
            for (std::size_t k = 0; k < 3; ++k) {
                const Vec<2> moved = unwrapped(s, st, k) - s.initial.position[k];
                worst_x = std::max(worst_x, (moved - imposed).norm());
                worst_v = std::max(worst_v, (st.velocity[k] - body.velocity.at(t)).norm());
            }
            worst_rigid = std::max(
                {worst_rigid, std::abs((unwrapped(s, st, 1) - unwrapped(s, st, 0)).x() - 1.25),
                 std::abs((unwrapped(s, st, 2) - unwrapped(s, st, 0)).x() - 2.5),
                 std::abs((unwrapped(s, st, 2) - unwrapped(s, st, 0)).y())});
            CHECK((st.body_displacement[0] - imposed).norm() == 0.0);
            CHECK((st.body_velocity[0] - body.velocity.at(t)).norm() == 0.0);
            // Momentum: what the gas lost in the interval, the body took (no walls).
            Vec<2> gas_momentum = Vec<2>::Zero();
            for (std::size_t i = 3; i < s.grain_count(); ++i) {
                gas_momentum += s.grains.mass[i] * st.velocity[i];
            }
            worst_load = std::max(
                worst_load,
                (st.body_force[0] * s.output_interval + (gas_momentum - gas_momentum0)).norm());
            gas_momentum0 = gas_momentum;
            worst_balance =
                std::max(worst_balance, std::abs(series(ed, energy_balance_column) - balance0));
        }
        const std::uint64_t hits = ed.engine().counts().collisions;
        INFO((lists ? "lists" : "cells")
             << ": " << hits << " collisions; worst |Δx| " << worst_x << ", |Δv| " << worst_v
             << ", rigidity " << worst_rigid << ", load " << worst_load << ", balance "
             << worst_balance);
        CHECK(hits > 150);
        // Positions: one advance per event of the grain, coordinates ≈ 16: round-off 10⁻¹⁴.
        CHECK(worst_x < 1e-12);
        CHECK(worst_v < 1e-12);
        CHECK(worst_rigid < 1e-12);
        // Momenta ≈ 3 m summed over 60 grains: round-off 10⁻¹⁴.
        CHECK(worst_load < 1e-12);
        CHECK(worst_balance < 1e-10);
        for (std::size_t k = 0; k < 3; ++k) {
            CHECK(ed.engine().collisions_of(k) == 0);
        }
    }
}

TEST_CASE("the torque on a body is r × P about its centre", "[ed][boundary]") {
    // A body of two grains at rest, centre (0, 0); a grain falls head-on (no gravity) on the
    // right one: P = (0, −2 m u) on the body, at the contact point x_1 + R (0, 1), whose arm
    // (1, R) gives T = 1 · (−2 m u) − R · 0.
    Scene<2> s;
    s.duration = 1.0;
    s.output_interval = 1.0;
    s.law.restitution = 1.0;
    s.ed.frame_collisions = 0;
    add_grain<2>(s, Vec<2>(-1.0, 0.0), Vec<2>::Zero(), 1.0, 1.0);
    add_grain<2>(s, Vec<2>(1.0, 0.0), Vec<2>::Zero(), 1.0, 1.0);
    s.grains.body[0] = s.grains.body[1] = 0;
    add_body<2>(s, Body<2>{});
    const double u = 2.0;
    add_grain<2>(s, Vec<2>(1.0, 1.5), Vec<2>(0.0, -u), 1.0, 1.0);
    const double m = s.grains.mass[2];
    EventDriven<2> ed(s);
    State<2> st = s.initial;
    ed.start(st);
    ed.advance(st, 1.0);
    CHECK(ed.engine().counts().collisions == 1);
    CHECK(st.velocity[2].y() == Approx(u));
    CHECK(st.body_force[0].x() == 0.0);
    CHECK(st.body_force[0].y() == Approx(-2.0 * m * u));
    CHECK(st.body_torque[0] == Approx(-2.0 * m * u));
    CHECK(st.position[0] == s.initial.position[0]);
}

TEST_CASE("ed declines servo axes, and rough collisions with a partly massive body",
          "[ed][boundary]") {
    Scene<2> s = floor_and_lid(4.0, 5.0, 1.0, 0.0);
    s.walls[1].servo_gain = 2.0;
    add_grain<2>(s, Vec<2>(1.0, 2.0), Vec<2>::Zero(), 1.0, 1.0);
    const std::string servo = cannot_run<2>("ed", s);
    CHECK(servo.find("ed: [[wall]] 1: servo_gain") == 0);
    CHECK(servo.find("no meaning for hard grains") != std::string::npos);
    CHECK_THROWS_AS(EventDriven<2>(s), SceneError);

    Scene<2> b = floor_and_lid(4.0, 5.0, 1.0, 1.0);
    add_grain<2>(b, Vec<2>(1.0, 2.0), Vec<2>::Zero(), 1.0, 1.0);
    b.grains.body[0] = 0;
    Body<2> lid;
    lid.control = {AxisControl::velocity, AxisControl::force};
    lid.mass = 2.0;
    add_body<2>(b, lid);
    CHECK(cannot_run<2>("ed", b).empty()); // smooth: n·W n is all a collision needs
    b.law.friction = 0.5;
    b.law.tangential_restitution = 0.0;
    const std::string mixed = cannot_run<2>("ed", b);
    CHECK(mixed.find("ed: [[body]] 0: a mass on some axes") == 0);
    CHECK(mixed.find("[law] friction = 0") != std::string::npos);
    b.bodies[0].control = {AxisControl::force, AxisControl::force};
    CHECK(cannot_run<2>("ed", b).empty()); // isotropic: Walton's law with m_j = M
    b.bodies[0].mass = 0.0;
    b.bodies[0].servo_gain = 1.0;
    CHECK(cannot_run<2>("ed", b).find("ed: [[body]] 0: servo_gain") == 0);
}

namespace {

// The first τ > 0 at which h + w τ + α τ²/2 reaches 0 while decreasing (a gap closing), +∞ if
// never: the roots in the form without cancellation. Right after a collision h ≈ 0 and a root
// ≈ 0 is where the gap opens, not closes.
double closing_time(double h, double w, double alpha) {
    if (alpha == 0.0) {
        return w < 0.0 ? h / -w : std::numeric_limits<double>::infinity();
    }
    const double disc = w * w - 2.0 * alpha * h;
    if (disc < 0.0) {
        return std::numeric_limits<double>::infinity();
    }
    const double q = -w + std::copysign(std::sqrt(disc), -w); // −w ± √disc, no cancellation
    const double r1 = q / alpha, r2 = 2.0 * h / q;
    for (const double root : {std::min(r1, r2), std::max(r1, r2)}) {
        if (root > 0.0 && w + alpha * root < 0.0) {
            return root;
        }
    }
    return std::numeric_limits<double>::infinity();
}

} // namespace

TEST_CASE("3D, gravity, e_N < 1: a massive lid sliding across flies its parabola",
          "[ed][boundary]") {
    // A sphere bounces between a fixed floor and a massive lid under pressure, which also slides
    // at an imposed speed across (no friction: it does not drag the sphere). Under gravity g the
    // sphere's and the lid's clearance is a quadratic of curvature g − P A/M along the normal.
    const double L = 4.0, H = 5.0, P = 0.5, M = 2.0, e = 0.95, g = 1.0;
    Scene<3> s;
    s.box.defined = true;
    s.box.lower = Vec<3>::Zero();
    s.box.upper = Vec<3>(L, H, L);
    s.box.periodic = {true, false, true};
    s.gravity = Vec<3>(0.0, -g, 0.0);
    Wall<3> floor;
    floor.normal = Vec<3>::UnitY();
    Wall<3> lid;
    lid.point = Vec<3>(0.0, H, 0.0);
    lid.normal = -Vec<3>::UnitY();
    lid.velocity = Vec<3>(0.3, 0.0, -0.2);
    lid.pressure = P;
    lid.area = L * L;
    lid.mass = M;
    s.walls = {floor, lid};
    s.initial.wall_point = {floor.point, lid.point};
    s.initial.wall_velocity = {Vec<3>::Zero(), lid.velocity};
    s.initial.wall_force = {Vec<3>::Zero(), Vec<3>::Zero()};
    s.law.restitution = e;
    s.law.tangential_restitution = -1.0;
    s.ed.frame_collisions = 0;
    // An inelastic sphere under a loaded lid ends in collapse (t ≈ 21 here): the run stops
    // before.
    s.duration = 15.0;
    s.output_interval = 0.25;
    add_grain<3>(s, Vec<3>(1.0, 2.0, 1.0), Vec<3>(0.4, 2.5, 0.1), 1.0, 1.0);
    const double m = s.grains.mass[0], r = 0.5, a = P * L * L / M;

    EventDriven<3> ed(s);
    State<3> st = s.initial;
    ed.start(st);
    double t = 0.0, y = 2.0, v = 2.5, Y = H, V = 0.0;
    int collisions = 0;
    double worst = 0.0, worst_slide = 0.0, worst_balance = 0.0;
    std::vector<double> row(ed.series_names().size());
    ed.series_values(row);
    const double balance0 = row[energy_balance_column];
    for (double out = s.output_interval; out <= s.duration + 1e-12; out += s.output_interval) {
        for (;;) {
            const double to_floor = closing_time(y - r, v, -g);
            const double to_lid = closing_time(Y - y - r, V - v, g - a);
            const double dt = std::min(to_floor, to_lid);
            if (t + dt > out) {
                break;
            }
            y += v * dt - 0.5 * g * dt * dt;
            v -= g * dt;
            Y += V * dt - 0.5 * a * dt * dt;
            V -= a * dt;
            t += dt;
            if (to_floor < to_lid) {
                v = -e * v;
            } else {
                // P_n = (1 + e) m* (v − V) on the lid along +y, m* = m M/(m + M).
                const double J = (1.0 + e) * m * M / (m + M) * (v - V);
                v -= J / m;
                V += J / M;
            }
            ++collisions;
        }
        const double tau = out - t;
        ed.advance(st, out);
        worst =
            std::max({worst, std::abs(st.wall_point[1].y() - (Y + V * tau - 0.5 * a * tau * tau)),
                      std::abs(st.wall_velocity[1].y() - (V - a * tau)),
                      std::abs(st.position[0].y() - (y + v * tau - 0.5 * g * tau * tau)),
                      std::abs(st.velocity[0].y() - (v - g * tau))});
        worst_slide = std::max({worst_slide, std::abs(st.wall_point[1].x() - 0.3 * out),
                                std::abs(st.wall_point[1].z() + 0.2 * out),
                                std::abs(st.wall_velocity[1].x() - 0.3)});
        ed.series_values(row);
        worst_balance = std::max(worst_balance, std::abs(row[energy_balance_column] - balance0));
    }
    INFO(collisions << " collisions; worst " << worst << ", slide " << worst_slide << ", balance "
                    << worst_balance);
    CHECK(collisions > 30);
    CHECK(ed.engine().counts().wall_collisions == static_cast<std::uint64_t>(collisions));
    CHECK(worst < 1e-12);
    CHECK(worst_slide < 1e-14);
    CHECK(worst_balance < 1e-12);
    CHECK(row[6] > 0.0); // dissipated
}

TEST_CASE("a rough inelastic gas under a sliding massive lid keeps its energy balance",
          "[ed][boundary]") {
    // Friction against the lid's imposed tangential motion and its normal recoil both work on
    // the grains: E_k + E_g + 𝒟 − 𝒲 constant, with 𝒲 = −Σ P·(u⁻ + u⁺)/2.
    Scene<2> s = floor_and_lid(10.0, 8.0, 0.4, 5.0);
    s.walls[1].velocity = Vec<2>(0.8, 0.0);
    s.initial.wall_velocity[1] = s.walls[1].velocity;
    s.gravity = Vec<2>(0.0, -0.5);
    s.law.restitution = 0.85;
    s.law.tangential_restitution = 0.3;
    s.law.friction = 0.4;
    // Inelastic grains under gravity come to rest on the floor, which rigid grains reach only
    // by collapse: the TC model keeps them bouncing (and its elastic collisions are in the
    // balance too).
    s.ed.tc = 1e-3;
    s.duration = 20.0;
    s.output_interval = 0.5;
    std::mt19937_64 rng(3);
    std::uniform_real_distribution<double> u(-2.0, 2.0);
    for (int k = 0; k < 24; ++k) {
        add_grain<2>(s, Vec<2>(0.7 + 2.0 * (k % 5), 1.0 + 1.5 * (k / 5)), Vec<2>(u(rng), u(rng)),
                     0.9, 1.0, 0.5 * u(rng));
    }
    EventDriven<2> ed(s);
    State<2> st = s.initial;
    ed.start(st);
    std::vector<double> row(ed.series_names().size());
    ed.series_values(row);
    const double balance0 = row[energy_balance_column];
    double worst = 0.0, scale = 0.0;
    for (double t = s.output_interval; t <= s.duration + 1e-12; t += s.output_interval) {
        ed.advance(st, t);
        ed.series_values(row);
        worst = std::max(worst, std::abs(row[energy_balance_column] - balance0));
        scale = std::max({scale, std::abs(row[boundary_work_column]), row[6]});
    }
    INFO(ed.engine().counts().wall_collisions << " wall collisions; |Δ balance| " << worst
                                              << " against 𝒲, 𝒟 up to " << scale);
    CHECK(ed.engine().counts().wall_collisions > 100);
    CHECK(std::abs(row[boundary_work_column]) > 1.0);
    // 𝒲 and 𝒟 reach 70 over ~10⁵ collisions, one rounding of ε·70 each: a random walk of
    // √(10⁵) · 10⁻¹⁴ ≈ 3 × 10⁻¹²; measured 6 × 10⁻¹³.
    CHECK(worst < 1e-13 * scale);
}

namespace {

// A gas between a floor and a massive lid, with a body on a velocity schedule and a massive
// one-grain body among it, in D dimensions; renumber_every as given.
template <int D>
Scene<D> driven_gas(std::int64_t renumber_every, bool lists) {
    Scene<D> s;
    s.box.defined = true;
    s.box.lower = Vec<D>::Zero();
    s.box.upper = Vec<D>::Constant(8.0);
    s.box.periodic.fill(true);
    s.box.periodic[1] = false;
    s.box.upper[1] = 12.0;
    Wall<D> floor;
    floor.normal = Vec<D>::UnitY();
    Wall<D> lid;
    lid.point = 12.0 * Vec<D>::UnitY();
    lid.normal = -Vec<D>::UnitY();
    lid.pressure = 0.2;
    lid.area = D == 2 ? 8.0 : 64.0;
    lid.mass = 4.0;
    s.walls = {floor, lid};
    s.initial.wall_point = {floor.point, lid.point};
    s.initial.wall_velocity = {Vec<D>::Zero(), Vec<D>::Zero()};
    s.initial.wall_force = {Vec<D>::Zero(), Vec<D>::Zero()};
    s.gravity[1] = -0.3;
    s.law.restitution = 0.95;
    s.law.friction = 0.2;
    s.law.tangential_restitution = 0.1;
    s.ed.renumber_every = renumber_every;
    s.ed.neighbours = lists ? EdNeighbours::lists : EdNeighbours::cells;
    s.ed.tc = 1e-3;
    s.ed.frame_collisions = 0;
    s.duration = 8.0;
    s.output_interval = 1.0;
    Body<D> body;
    body.velocity.time = {0.0, 2.0, 5.0};
    body.velocity.value = {Vec<D>::Zero(), Vec<D>::UnitX(), -0.5 * Vec<D>::UnitX()};
    add_body<D>(s, body);
    for (int k = 0; k < 2; ++k) {
        add_grain<D>(s, Vec<D>::Constant(1.0) + Vec<D>::UnitY() * 5.0 + 1.5 * k * Vec<D>::UnitX(),
                     Vec<D>::Zero(), 1.0, 1.0);
        s.grains.body.back() = 0;
    }
    // A heavy grain, a massive body on every axis, no external force (bodies pass through
    // walls: under its weight it would leave through the floor), launched up into the gas.
    Body<D> heavy;
    heavy.control.fill(AxisControl::force);
    heavy.mass = 3.0;
    heavy.velocity.constant = 0.5 * Vec<D>::UnitX() + 0.7 * Vec<D>::UnitY();
    add_body<D>(s, heavy);
    add_grain<D>(s, Vec<D>::Constant(0.75) + Vec<D>::UnitX() * 4.25 + Vec<D>::UnitY() * 3.75,
                 Vec<D>::UnitX(), 1.0, 1.0);
    s.grains.body.back() = 1;
    std::mt19937_64 rng(5);
    std::uniform_real_distribution<double> u(-1.5, 1.5);
    for (int k = 0; k < 40; ++k) {
        // Rows of 8, one spacing apart, below and above the body's row (y = 6).
        constexpr std::array<double, 5> rows{1.0, 2.5, 7.0, 8.5, 10.0};
        Vec<D> x = Vec<D>::Constant(0.75);
        x[0] += static_cast<double>(k % 8);
        x[1] = rows[static_cast<std::size_t>(k / 8)];
        Vec<D> v;
        for (int a = 0; a < D; ++a) {
            v[a] = u(rng);
        }
        add_grain<D>(s, x, v, 0.8, 1.0);
    }
    return s;
}

template <int D>
void check_renumbering_bits(bool lists) {
    const Scene<D> a = driven_gas<D>(0, lists), b = driven_gas<D>(1, lists);
    EventDriven<D> ea(a), eb(b);
    State<D> sa = a.initial, sb = b.initial;
    ea.start(sa);
    eb.start(sb);
    std::vector<double> row(ea.series_names().size());
    ea.series_values(row);
    const double balance0 = row[energy_balance_column];
    for (double t = 1.0; t <= a.duration; t += 1.0) {
        ea.advance(sa, t);
        eb.advance(sb, t);
        for (std::size_t i = 0; i < a.grain_count(); ++i) {
            REQUIRE(sa.position[i] == sb.position[i]);
            REQUIRE(sa.velocity[i] == sb.velocity[i]);
        }
        CHECK(sa.wall_point[1] == sb.wall_point[1]);
        CHECK(sa.wall_force[1] == sb.wall_force[1]);
        CHECK(sa.body_force[0] == sb.body_force[0]);
        CHECK(sa.body_velocity[1] == sb.body_velocity[1]);
        ea.series_values(row);
        CHECK(row[energy_balance_column] == Approx(balance0).margin(1e-11));
        // The body's two grains stay 1.5 apart along x.
        CHECK((unwrapped(a, sa, 1) - unwrapped(a, sa, 0) - 1.5 * Vec<D>::UnitX()).norm() < 1e-13);
    }
    INFO((lists ? "lists: " : "cells: ") << ea.engine().counts().collisions << " collisions, "
                                         << ea.engine().counts().wall_collisions << " with walls, "
                                         << eb.engine().renumberings() << " renumberings");
    CHECK(eb.engine().renumberings() > 5);
    CHECK(ea.engine().counts().wall_collisions > 50);
    CHECK(ea.engine().counts().events == eb.engine().counts().events);
    CHECK(sa.body_velocity[1] != a.bodies[1].velocity.constant); // the heavy grain was hit
}

} // namespace

TEST_CASE("driven boundaries give the same bits with and without renumbering, cells and lists",
          "[ed][boundary]") {
    for (const bool lists : {false, true}) {
        check_renumbering_bits<2>(lists);
        check_renumbering_bits<3>(lists);
    }
}

namespace {

// A smooth elastic gas of 30 disks in a periodic box; grain 0 has diameter 1.5 and is, if
// `body`, a massive body of one grain (every axis a force axis, no force) of its own mass.
Scene<2> gas_with_heavy_grain(bool body, double friction) {
    Scene<2> s;
    s.box.defined = true;
    s.box.lower = Vec<2>::Zero();
    s.box.upper = Vec<2>(12.0, 12.0);
    s.box.periodic = {true, true};
    s.duration = 10.0;
    s.output_interval = 0.5;
    s.law.restitution = friction > 0.0 ? 0.9 : 1.0;
    s.law.friction = friction;
    s.law.tangential_restitution = friction > 0.0 ? 0.2 : -1.0;
    s.ed.frame_collisions = 0;
    add_grain<2>(s, Vec<2>(6.0, 6.0), Vec<2>(0.2, -0.1), 1.5, 3.0);
    std::mt19937_64 rng(9);
    std::uniform_real_distribution<double> u(-2.0, 2.0);
    for (int k = 0; k < 30; ++k) {
        const Vec<2> x(1.0 + 2.0 * (k % 6), 1.0 + 2.0 * (k / 6) + (k / 6 >= 3 ? 2.0 : 0.0));
        add_grain<2>(s, x, Vec<2>(u(rng), u(rng)), 0.8, 1.0);
    }
    if (body) {
        s.grains.body[0] = 0;
        Body<2> heavy;
        heavy.control = {AxisControl::force, AxisControl::force};
        heavy.mass = s.grains.mass[0];
        heavy.velocity.constant = s.initial.velocity[0];
        add_body<2>(s, heavy);
    }
    return s;
}

} // namespace

TEST_CASE("a massive body of one grain is a free grain that does not turn", "[ed][boundary]") {
    // Smooth collisions never turn a grain: the body (W = I/M) and a free grain of mass M
    // collide by the same numbers, so the two runs agree.
    const Scene<2> a = gas_with_heavy_grain(/*body=*/true, 0.0);
    const Scene<2> b = gas_with_heavy_grain(/*body=*/false, 0.0);
    EventDriven<2> ea(a), eb(b);
    State<2> sa = a.initial, sb = b.initial;
    ea.start(sa);
    eb.start(sb);
    double worst = 0.0, worst_load = 0.0;
    Vec<2> v_before = sa.body_velocity[0];
    for (double t = a.output_interval; t <= a.duration + 1e-12; t += a.output_interval) {
        ea.advance(sa, t);
        eb.advance(sb, t);
        for (std::size_t i = 0; i < a.grain_count(); ++i) {
            worst = std::max({worst, (unwrapped(a, sa, i) - unwrapped(b, sb, i)).norm(),
                              (sa.velocity[i] - sb.velocity[i]).norm()});
        }
        CHECK((sa.body_displacement[0] - (unwrapped(a, sa, 0) - a.initial.position[0])).norm() <
              1e-12);
        CHECK(sa.body_velocity[0] == sa.velocity[0]);
        // The body's momentum balance: M ΔV = F Δt (its load, no external force).
        worst_load = std::max(worst_load, (a.bodies[0].mass * (sa.body_velocity[0] - v_before) -
                                           sa.body_force[0] * a.output_interval)
                                              .norm());
        v_before = sa.body_velocity[0];
    }
    INFO(ea.engine().counts().collisions << " collisions; worst " << worst << ", load "
                                         << worst_load);
    CHECK(ea.engine().counts().collisions > 100);
    CHECK(ea.engine().counts().collisions == eb.engine().counts().collisions);
    CHECK(worst < 1e-12);
    CHECK(worst_load < 1e-12);
}

TEST_CASE("a rough gas with a massive body conserves momentum and its energy balance",
          "[ed][boundary]") {
    // Isotropic W = I/M with friction: Walton's law with m_j = M and no rotation of the body.
    // No walls, no gravity: Σ m v of the gas + M V of the body is conserved.
    const Scene<2> s = gas_with_heavy_grain(/*body=*/true, 0.4);
    EventDriven<2> ed(s);
    State<2> st = s.initial;
    ed.start(st);
    const double M = s.bodies[0].mass;
    auto momentum = [&] {
        Vec<2> p = M * st.body_velocity[0];
        for (std::size_t i = 1; i < s.grain_count(); ++i) {
            p += s.grains.mass[i] * st.velocity[i];
        }
        return p;
    };
    const Vec<2> p0 = momentum();
    std::vector<double> row(ed.series_names().size());
    ed.series_values(row);
    const double balance0 = row[energy_balance_column];
    double worst_p = 0.0, worst_e = 0.0;
    for (double t = s.output_interval; t <= s.duration + 1e-12; t += s.output_interval) {
        ed.advance(st, t);
        worst_p = std::max(worst_p, (momentum() - p0).norm());
        ed.series_values(row);
        worst_e = std::max(worst_e, std::abs(row[energy_balance_column] - balance0));
    }
    INFO(ed.engine().counts().collisions << " collisions; momentum " << worst_p << ", balance "
                                         << worst_e << ", dissipated " << row[6]);
    CHECK(ed.engine().counts().collisions > 50);
    CHECK(row[6] > 1.0);
    CHECK(worst_p < 1e-12);
    CHECK(worst_e < 1e-12);
}

TEST_CASE("a lid of glued grains, massive along its normal, on an elastic gas", "[ed][boundary]") {
    // control = [velocity, force]: the lid slides at 0.3 across and responds along y to
    // F_ext = −P A and the gas (smooth collisions, n·W n = n_y²/M). Each interval is its
    // momentum balance, M ΔV_y = (F_ext + F) Δt, to round-off; its grains stay rigid.
    const double width = 10.0, height = 12.0, P = 0.3, M = 6.0;
    Scene<2> s = floor_and_lid(width, height + 5.0, P, M);
    s.walls.pop_back(); // the lid is the body
    s.initial.wall_point.pop_back();
    s.initial.wall_velocity.pop_back();
    s.initial.wall_force.pop_back();
    s.duration = 60.0;
    s.output_interval = 1.0;
    Body<2> lid;
    lid.control = {AxisControl::velocity, AxisControl::force};
    lid.velocity.constant = Vec<2>(0.3, 0.0);
    lid.force = Vec<2>(0.0, -P * width);
    lid.mass = M;
    add_body<2>(s, lid);
    for (int k = 0; k < 10; ++k) {
        add_grain<2>(s, Vec<2>(0.5 + k, height), Vec<2>::Zero(), 1.0, 1.0);
        s.grains.body.back() = 0;
    }
    std::mt19937_64 rng(21);
    std::normal_distribution<double> gauss(0.0, 1.0);
    for (int k = 0; k < 40; ++k) {
        add_grain<2>(s, Vec<2>(1.0 + 2.0 * (k % 5), 1.0 + 1.25 * (k / 5)),
                     Vec<2>(gauss(rng), gauss(rng)), 0.8, 1.0);
    }
    EventDriven<2> ed(s);
    State<2> st = s.initial;
    ed.start(st);
    std::vector<double> row(ed.series_names().size());
    ed.series_values(row);
    const double balance0 = row[energy_balance_column];
    double worst_momentum = 0.0, worst_rigid = 0.0, worst_e = 0.0, worst_slide = 0.0;
    double v_before = 0.0;
    for (double t = s.output_interval; t <= s.duration + 1e-12; t += s.output_interval) {
        ed.advance(st, t);
        const double V = st.body_velocity[0].y();
        worst_momentum = std::max(
            worst_momentum, std::abs(M * (V - v_before) -
                                     (lid.force.y() + st.body_force[0].y()) * s.output_interval));
        v_before = V;
        worst_slide = std::max(worst_slide, std::abs(st.body_velocity[0].x() - 0.3));
        for (std::size_t k = 1; k < 10; ++k) {
            const Vec<2> gap = unwrapped(s, st, k) - unwrapped(s, st, 0);
            worst_rigid = std::max(worst_rigid, (gap - Vec<2>(static_cast<double>(k), 0.0)).norm());
        }
        ed.series_values(row);
        worst_e = std::max(worst_e, std::abs(row[energy_balance_column] - balance0));
    }
    INFO(ed.engine().counts().collisions << " collisions; lid at " << st.body_displacement[0].y()
                                         << "; momentum " << worst_momentum << ", rigidity "
                                         << worst_rigid << ", balance " << worst_e);
    CHECK(ed.engine().counts().collisions > 500);
    // The gas (n T ≈ 0.33 at the start) lifts the lid a little against P = 0.3.
    CHECK(std::abs(st.body_displacement[0].y()) > 0.1);
    CHECK(worst_momentum < 1e-12);
    CHECK(worst_slide == 0.0);
    CHECK(worst_rigid < 1e-12);
    CHECK(worst_e < 1e-11);
}
