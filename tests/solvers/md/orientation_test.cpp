// md integrates orientations lazily (solvers/md/molecular_dynamics.hpp): a grain's quaternion is
// brought up to date only when its spin is about to change and at output instants. These cases
// check that this is the rotation that a step-by-step integration gives, on the oblique sliding
// impact of validation/md/collision (friction changes both spins during the contact).
//
// Tolerances. In free flight the lazy update is one exact rotation exp(ω t/2), so the result is
// the closed form up to a few round-offs (1e-14). Against the step-by-step run, the same rotations
// are composed in different groupings: each of the ≈ 1500 products adds at most a few ε, so
// 1e-12 bounds the difference even if all the round-offs added up (measured: 2e-15).
#include "tests/solvers/md/md_validation_support.hpp"

#include <Eigen/Geometry>

#include <cmath>

using namespace grains;
using namespace grains::md_validation;

namespace {

const std::vector<std::string> spinning = {"grain.0.angular_velocity=[30.0, -20.0, 50.0]",
                                           "grain.1.angular_velocity=[-10.0, 40.0, 20.0]"};

// The rotation angle between two unit quaternions (q and −q are the same orientation).
double orientation_distance(const Eigen::Quaterniond& a, const Eigen::Quaterniond& b) {
    return 2.0 * std::asin(std::min(1.0, (a.conjugate() * b).vec().norm()));
}

Eigen::Quaterniond free_rotation(const Vec<3>& w, double t) {
    const double angle = w.norm() * t;
    return Eigen::Quaterniond(Eigen::AngleAxisd(angle, w.normalized()));
}

} // namespace

TEST_CASE("md orientation: free flight turns each grain by exp(omega t / 2)",
          "[solvers][md][validation]") {
    const Scene<3> scene = load<3>("collision/oblique_3d.toml", spinning);
    MolecularDynamics<3> md(scene);
    State<3> s = scene.initial;
    md.start(s);
    const double t = 1e-4; // the contact starts at ≈ 1.2e-4
    md.advance(s, t);
    REQUIRE(md.steps() > 50);
    for (std::size_t i = 0; i < 2; ++i) {
        const Eigen::Quaterniond expected =
            free_rotation(scene.initial.angular_velocity[i], s.time) * scene.initial.orientation[i];
        INFO("grain " << i << ": distance to the free rotation "
                      << orientation_distance(s.orientation[i], expected));
        CHECK(orientation_distance(s.orientation[i], expected) < 1e-14);
        CHECK(std::abs(s.orientation[i].norm() - 1.0) < 1e-15);
    }
}

TEST_CASE("md orientation: the lazy integration is the step-by-step one through an impact",
          "[solvers][md][validation]") {
    const Scene<3> scene = load<3>("collision/oblique_3d.toml", spinning);
    MolecularDynamics<3> lazy(scene), stepped(scene);
    State<3> a = scene.initial, b = scene.initial;
    lazy.start(a);
    stepped.start(b);
    lazy.advance(a, scene.duration); // one call: spins change only during the contact
    while (stepped.steps() < lazy.steps()) {
        step_once(stepped, b); // an output instant at every step
    }
    REQUIRE(b.time == a.time);
    for (std::size_t i = 0; i < 2; ++i) {
        // The impact changed the spin: the orientation is not the free rotation at the initial
        // spin (1.6e-3 rad away for the small grain, 1.0e-4 for the large one, against round-off
        // differences of 1e-15), so the comparison is not trivially met.
        const Eigen::Quaterniond free =
            free_rotation(scene.initial.angular_velocity[i], a.time) * scene.initial.orientation[i];
        CHECK(orientation_distance(a.orientation[i], free) > 1e-5);
        INFO("grain " << i << ": lazy against step-by-step "
                      << orientation_distance(a.orientation[i], b.orientation[i]));
        CHECK(orientation_distance(a.orientation[i], b.orientation[i]) < 1e-12);
        CHECK(std::abs(a.orientation[i].norm() - 1.0) < 1e-15);
    }
}
