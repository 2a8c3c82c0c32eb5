// cd's frame forces and loads as output-interval means (docs/theory/cd.md, "Reported forces"):
// each contact's impulse F_cᵀ r_c summed over the steps of the interval, divided by the time
// stepped T, the contacts that left the Verlet list within the interval included.
//
// What is exact. A step changes a free grain's momentum by m g Δt + Σ_c ±F_cᵀ r_c (the velocity
// update v⁺ = v_free + M⁻¹ Hᵀ r), so over an interval m Δv − m g T = Σ_frame ±f T, where the sum
// runs over the frame's contacts of the grain (−f on grain i, +f on grain j). Both sides add the
// same percussions in different orders: they agree to round-off, k ε max|P| over k steps; the
// tests allow 10⁻¹² of the momentum scale (m v or m g T), far above k ε = 2·10⁻¹³ at k = 1000.
// A wall's load in State is accumulated per wall, the frame's per contact: the same impulses, to
// the same round-off.
//
// Scenes: 2D disks of d = 1, ρ = 1 (m = π/4), Δt = 10⁻³, τ = 10⁻¹⁰ unless said, the default
// candidate skin (0.1 d): a grain more than 0.1 d from a body leaves the list at the next rebuild.
#include "tests/solvers/cd/cd_validation_support.hpp"

#include <cmath>
#include <numbers>

using namespace grains;
using namespace grains::cd_validation;

namespace {

namespace cd_averaging {

constexpr double dt = 1e-3;

Scene<2> base(double duration, double g) {
    Scene<2> s;
    s.duration = duration;
    s.output_interval = duration;
    s.gravity = Vec<2>(0.0, -g);
    s.law.friction = 0.5;
    s.cd.timestep = dt;
    s.cd.tolerance = 1e-10;
    s.cd.max_iterations = 100000;
    return s;
}

void disk(Scene<2>& s, double x, double y, const Vec<2>& v = Vec<2>::Zero()) {
    add_grain<2>(s, Vec<2>(x, y), v, 1.0, 1.0, 0.0, identity_orientation<2>(), false);
}

void wall(Scene<2>& s, const Vec<2>& point, const Vec<2>& normal) {
    Wall<2> w;
    w.point = point;
    w.normal = normal;
    s.walls.push_back(w);
    s.initial.wall_point.push_back(w.point);
    s.initial.wall_velocity.push_back(w.velocity);
    s.initial.wall_force.push_back(Vec<2>::Zero());
}

double rebuilds(const ContactDynamics<2>& cd) {
    const std::vector<std::string> names = cd.series_names();
    std::vector<double> values(names.size());
    cd.series_values(values);
    for (std::size_t k = 0; k < names.size(); ++k) {
        if (names[k] == "neighbour_rebuilds") {
            return values[k];
        }
    }
    FAIL("no series neighbour_rebuilds");
    return 0.0;
}

// Advances one interval to `until` and checks every free grain's momentum balance and every
// wall's load against the frame's contacts; returns the frame.
FrameContacts<2> balanced_interval(const Scene<2>& scene, ContactDynamics<2>& cd, State<2>& s,
                                   double until) {
    const std::vector<Vec<2>> v0 = s.velocity;
    const double t0 = s.time;
    cd.advance(s, until);
    const double T = s.time - t0;
    FrameContacts<2> f;
    cd.contacts(s, f);
    const std::size_t n = s.size();
    std::vector<Vec<2>> received(n, Vec<2>::Zero());
    std::vector<Vec<2>> wall_received(scene.walls.size(), Vec<2>::Zero());
    for (std::size_t c = 0; c < f.size(); ++c) {
        received[f.i[c]] -= f.force[c] * T;
        if (f.j[c] < n) {
            received[f.j[c]] += f.force[c] * T;
        } else {
            wall_received[f.j[c] - n] += f.force[c] * T;
        }
    }
    for (std::size_t i = 0; i < n; ++i) {
        const double m = scene.grains.mass[i];
        const Vec<2> change = m * (s.velocity[i] - v0[i]) - m * scene.gravity * T;
        const double scale =
            m * std::max({v0[i].norm(), s.velocity[i].norm(), scene.gravity.norm() * T});
        INFO("grain " << i << ": m Δv − m g T " << change.transpose() << ", frame impulses "
                      << received[i].transpose());
        CHECK((change - received[i]).norm() <= 1e-12 * scale);
    }
    for (std::size_t w = 0; w < scene.walls.size(); ++w) {
        const double scale = std::max(1.0, wall_received[w].norm());
        INFO("wall " << w << ": load × T " << (s.wall_force[w] * T).transpose()
                     << ", frame impulses " << wall_received[w].transpose());
        CHECK((s.wall_force[w] * T - wall_received[w]).norm() <= 1e-12 * scale);
    }
    return f;
}

// A settled frictional pile in a box: 4 grains on the floor between two walls, 3 in their
// hollows.
Scene<2> pile() {
    Scene<2> s = base(0.3, 1.0);
    s.law.restitution = 0.0;
    wall(s, Vec<2>(0.0, 0.0), Vec<2>(0.0, 1.0));
    wall(s, Vec<2>(-0.5, 0.0), Vec<2>(1.0, 0.0));
    wall(s, Vec<2>(3.5, 0.0), Vec<2>(-1.0, 0.0));
    for (int k = 0; k < 4; ++k) {
        disk(s, k, 0.5);
    }
    for (int k = 0; k < 3; ++k) {
        disk(s, k + 0.5, 0.5 + std::sqrt(3.0) / 2.0 + 1e-9);
    }
    return s;
}

} // namespace cd_averaging

} // namespace

using namespace cd_averaging;

TEST_CASE("cd averaging: two grains collide and part within the interval, the pair's impulse "
          "kept in the frame",
          "[cd][averaging]") {
    // Head-on at ±1, e_N = 1, no gravity: they meet at t ≈ 0.4 and are 1.2 d apart at t = 1,
    // far past the skin, so the pair left the list; the frame still holds its impulse,
    // 2 m |v| along the line of centres.
    Scene<2> scene = base(1.0, 0.0);
    scene.law.restitution = 1.0;
    disk(scene, 0.0, 0.0, Vec<2>(1.0, 0.0));
    disk(scene, 1.8, 0.0, Vec<2>(-1.0, 0.0));
    ContactDynamics<2> cd(scene);
    State<2> s = scene.initial;
    cd.start(s);
    FrameContacts<2> at_start;
    cd.contacts(s, at_start);
    CHECK(at_start.size() == 0); // the frame at t = 0 has no interval: no contact
    const FrameContacts<2> f = balanced_interval(scene, cd, s, 1.0);
    REQUIRE(f.size() == 1);
    CHECK(rebuilds(cd) >= 2);
    CHECK(s.position[1].x() - s.position[0].x() > 1.0 + 0.1);
    const double m = scene.grains.mass[0];
    CHECK(f.force[0].x() * 1.0 == Approx(2.0 * m).epsilon(1e-12));
    CHECK(std::abs(f.force[0].y()) <= 1e-15);
    CHECK(f.status[0] == 1); // frictionless impact: inside the cone
}

TEST_CASE("cd averaging: a bouncing grain's wall contact leaves and returns within the interval, "
          "one contact of the frame, balanced",
          "[cd][averaging]") {
    // Dropped from a gap of 0.5 with e_N = 0.8: impacts at t ≈ 1.0, 2.6, 3.9, 4.9 …, each apex
    // 0.64 of the last, above the skin until the apex falls below 0.1 d (after six bounces);
    // over T = 6 the contact appears and leaves several times, and the wall's load and the
    // frame's single grain–wall contact both carry the impulse m Δv − m g T.
    Scene<2> scene = base(6.0, 1.0);
    scene.law.restitution = 0.8;
    scene.law.friction = 0.0;
    wall(scene, Vec<2>(0.0, 0.0), Vec<2>(0.0, 1.0));
    disk(scene, 0.0, 1.0);
    ContactDynamics<2> cd(scene);
    State<2> s = scene.initial;
    cd.start(s);
    const FrameContacts<2> f = balanced_interval(scene, cd, s, 6.0);
    REQUIRE(f.size() == 1);
    CHECK(f.j[0] == 1); // the wall
    CHECK(rebuilds(cd) >= 4);
    // A second interval on the same grain: the accumulators start again.
    balanced_interval(scene, cd, s, 8.0);
}

TEST_CASE("cd averaging: the contacts of a pile collapsing in a box change within the interval, "
          "each grain's momentum and each wall's load balanced",
          "[cd][averaging]") {
    // The pile without its right wall's support, set moving sideways: grains roll, collide and
    // part (e_N = 0.5), over two intervals of 0.25 with rebuilds.
    Scene<2> scene = pile();
    scene.law.restitution = 0.5;
    // The balance holds for whatever percussions a step applies, converged or not: a loose
    // tolerance and few iterations keep the case fast.
    scene.cd.tolerance = 1e-6;
    scene.cd.max_iterations = 200;
    scene.walls[2].point.x() = 6.0;
    scene.initial.wall_point[2].x() = 6.0;
    for (std::size_t i = 4; i < scene.initial.velocity.size(); ++i) {
        scene.initial.velocity[i] = Vec<2>(1.0, 0.5);
    }
    ContactDynamics<2> cd(scene);
    State<2> s = scene.initial;
    cd.start(s);
    const FrameContacts<2> f = balanced_interval(scene, cd, s, 0.25);
    CHECK(f.size() > 0);
    CHECK(rebuilds(cd) >= 2);
    balanced_interval(scene, cd, s, 0.5);
}

TEST_CASE("cd averaging: at rest the interval mean is the last step's force, to the solver "
          "tolerance",
          "[cd][averaging]") {
    // The settled pile: at rest, every step solves the same problem from the last one's
    // percussions (warm start), so each step's percussions differ by the solver's stopping
    // error, τ s with s ≈ the largest percussion: the mean over 100 steps and a one-step
    // interval's forces agree to τ max|f|, 10⁻¹⁰ of the largest force; 10⁻⁸ allowed.
    const Scene<2> scene = pile();
    ContactDynamics<2> cd(scene);
    State<2> s = scene.initial;
    cd.start(s);
    cd.advance(s, 0.3);
    cd.advance(s, 0.4);
    FrameContacts<2> mean, last;
    cd.contacts(s, mean);
    const std::vector<Vec<2>> wall_mean = s.wall_force;
    step_once(cd, s);
    cd.contacts(s, last);
    REQUIRE(mean.size() == last.size());
    REQUIRE(mean.size() >= 10); // of 4 floor, 2 side, 3 bottom, 6 top–bottom pairs
    double largest = 0.0;
    for (const Vec<2>& f : last.force) {
        largest = std::max(largest, f.norm());
    }
    for (std::size_t c = 0; c < mean.size(); ++c) {
        INFO("contact " << mean.i[c] << "–" << mean.j[c] << ": mean " << mean.force[c].transpose()
                        << ", last step " << last.force[c].transpose());
        CHECK(mean.i[c] == last.i[c]);
        CHECK(mean.j[c] == last.j[c]);
        CHECK((mean.force[c] - last.force[c]).norm() <= 1e-8 * largest);
        CHECK(mean.status[c] == last.status[c]);
    }
    for (std::size_t w = 0; w < scene.walls.size(); ++w) {
        CHECK((wall_mean[w] - s.wall_force[w]).norm() <= 1e-8 * largest);
    }
    // The walls carry the pile's weight (the side walls part of it, by friction).
    double carried = 0.0;
    for (const Vec<2>& f : s.wall_force) {
        carried -= f.y();
    }
    CHECK(carried == Approx(7.0 * scene.grains.mass[0]).epsilon(1e-8));
}
