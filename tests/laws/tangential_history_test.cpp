// Objectivity of the tangential spring (PHYSICS.md §1): carried with any rigid motion of the
// pair it keeps its magnitude and turns with the pair, so it neither creates nor destroys energy.
#include "laws/tangential_history.hpp"

#include <catch2/catch.hpp>

#include <cmath>
#include <numbers>
#include <random>

using namespace grains;

namespace {

Eigen::Matrix3d rotation(const Vec<3>& axis, double angle) {
    return Eigen::AngleAxisd(angle, axis.normalized()).toRotationMatrix();
}

} // namespace

TEST_CASE("2D: the spring turns with the contact normal, magnitude kept", "[laws][tangential]") {
    const Vec<2> n0(1.0, 0.0);
    const Vec<2> f0(0.0, 2.5); // tangent
    for (double angle : {1e-6, 0.01, 0.3, 2.0}) {
        const Vec<2> n(std::cos(angle), std::sin(angle));
        const Vec<2> f = tangential_history::transport<2>(f0, n0, n, 0.0, 1e-3);
        CHECK(f.norm() == Approx(2.5).epsilon(1e-14));
        CHECK(std::abs(f.dot(n)) < 1e-14);
        // Exactly the rotated spring: (−sin, cos) × 2.5.
        CHECK(f.isApprox(Vec<2>(-std::sin(angle), std::cos(angle)) * 2.5, 1e-14));
    }
}

TEST_CASE("3D: under a rigid rotation of the pair the spring rotates with it",
          "[laws][tangential]") {
    std::mt19937_64 rng(7);
    std::normal_distribution<double> gauss;
    for (int trial = 0; trial < 200; ++trial) {
        const Vec<3> n0 = Vec<3>(gauss(rng), gauss(rng), gauss(rng)).normalized();
        Vec<3> f0 = Vec<3>(gauss(rng), gauss(rng), gauss(rng));
        f0 -= f0.dot(n0) * n0;
        // A rigid rotation Ω dt of the whole pair: both grains spin with Ω, the normal turns.
        const Vec<3> omega = Vec<3>(gauss(rng), gauss(rng), gauss(rng));
        const double dt = 1e-3;
        const Eigen::Matrix3d R = rotation(omega, omega.norm() * dt);
        const Vec<3> n = R * n0;
        const Vec<3> f = tangential_history::transport<3>(f0, n0, n, omega, dt);
        // Transport = smallest rotation n0 → n, then spin about n by (Ω·n) dt: for a rigid
        // rotation this equals R to second order in Ω dt (the two rotations commute to O(dt²)).
        CHECK((f - R * f0).norm() < 1e-5 * f0.norm());
        CHECK(f.norm() == Approx(f0.norm()).epsilon(1e-13)); // energy ‖f‖²/2k_t unchanged
        CHECK(std::abs(f.dot(n)) < 1e-13 * f0.norm());
    }
}

TEST_CASE("3D: a long rigid rotation, step by step, leaves the spring fixed in the pair's frame",
          "[laws][tangential]") {
    // Rotate a pair by a full turn about an oblique axis in 10⁴ steps: the spring, carried each
    // step, must come back to where it started (relative to the pair), with its magnitude.
    const Vec<3> omega =
        Vec<3>(0.3, -1.0, 0.7) * (2 * std::numbers::pi / Vec<3>(0.3, -1.0, 0.7).norm());
    const int steps = 10000;
    const double dt = 1.0 / steps;
    const Eigen::Matrix3d R = rotation(omega, omega.norm() * dt);
    Vec<3> n = Vec<3>(1.0, 2.0, 2.0) / 3.0;
    const Vec<3> n_start = n;
    Vec<3> f = Vec<3>(2.0, -1.0, 0.0);
    f -= f.dot(n) * n;
    const Vec<3> f_start = f;
    for (int k = 0; k < steps; ++k) {
        // md measures every normal afresh as ℓ/‖ℓ‖: a unit vector to round-off, not R^k n.
        const Vec<3> next = (R * n).normalized();
        f = tangential_history::transport<3>(f, n, next, omega, dt);
        n = next;
    }
    CHECK((n - n_start).norm() < 1e-10);
    // Each step rounds the magnitude by about one ulp, in the same direction: 10⁴ steps × 4 ε.
    CHECK(f.norm() == Approx(f_start.norm()).epsilon(steps * 4 * 2.2e-16));
    // The per-step error is O(dt³) (the splitting of the rotation), a whole turn O(dt²).
    CHECK((f - f_start).norm() < 1e-6 * f_start.norm());
}

TEST_CASE("a spinning pair twists its spring about the normal (drilling)", "[laws][tangential]") {
    const Vec<3> n(0.0, 0.0, 1.0);
    const Vec<3> f(1.0, 0.0, 0.0);
    const Vec<3> spin(0.0, 0.0, std::numbers::pi / 2); // a quarter turn per unit time about n
    const Vec<3> g = tangential_history::transport<3>(f, n, n, spin, 1.0);
    CHECK(g.isApprox(Vec<3>(0.0, 1.0, 0.0), 1e-14));
}
