// validation/md/incline: a grain rolling or sliding down an incline, and a grain launched
// sliding on a flat wall until it rolls, against rigid-body mechanics with Coulomb friction
// (validation/md/incline/README.md).
//
// Tolerance. The issue asks for 1 %; what separates md from rigid-body mechanics here is far
// smaller, and the tests assert 0.2 %, ten times the error budget: the lever arm is
// a = R − h/2 instead of R (h/R ≈ 1.5e-4, so the rolling acceleration g sin θ/(1 + I/(m a²))
// moves by ≈ 1e-4); the tangential spring, undamped, oscillates about its mean (period
// ≈ τ_c ≈ 0.03, a velocity amplitude of a few 1e-4) and the fits over ≈ 100 periods average it
// out to ≈ 1e-4. Measured errors are below 1.5e-4 (README).
#include "tests/solvers/md/md_validation_support.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

using namespace grains;
using namespace grains::md_validation;

namespace {

// Velocity along x, and the slip velocity of the contact point (on the wall, whose normal is
// the last axis): v_x + ω a in 2D (ω about z, contact point at −a ŷ), v_x − ω_y a in 3D.
struct Sample {
    double time;
    double velocity;
    double slip;
};

template <int D>
std::vector<Sample> trajectory(const Scene<D>& scene) {
    MolecularDynamics<D> md(scene);
    State<D> s = scene.initial;
    md.start(s);
    std::vector<Sample> out;
    const double r = 0.5 * scene.grains.diameter[0];
    while (s.time < scene.duration - 0.5 * md.model().timestep) {
        step_once(md, s);
        const double a = r - 0.5 * wall_overlap(scene, s, 0, 0);
        double spin_term;
        if constexpr (D == 2) {
            spin_term = s.angular_velocity[0] * a;
        } else {
            spin_term = -s.angular_velocity[0].y() * a;
        }
        out.push_back({s.time, s.velocity[0].x(), s.velocity[0].x() + spin_term});
    }
    return out;
}

// Least-squares line through the velocity (or the slip) over [from, to].
Line fit_samples(const std::vector<Sample>& samples, double from, double to, bool slip = false) {
    std::vector<double> t, y;
    for (const Sample& p : samples) {
        if (p.time >= from && p.time <= to) {
            t.push_back(p.time);
            y.push_back(slip ? p.slip : p.velocity);
        }
    }
    REQUIRE(t.size() > 100);
    return fit_line(t, y);
}

// Largest |slip| over [from, to].
double largest_slip(const std::vector<Sample>& samples, double from, double to) {
    double largest = 0.0;
    for (const Sample& p : samples) {
        if (p.time >= from && p.time <= to) {
            largest = std::max(largest, std::abs(p.slip));
        }
    }
    return largest;
}

// Amplitude of the slip velocity of a sticking contact whose tangential force oscillates by
// ±ΔF about its mean: the contact point is a mass m_t = m/(1 + m R²/I) on the spring k_t, so
// its velocity swings by ΔF/√(k_t m_t).
template <int D>
double slip_amplitude(const Scene<D>& scene, double force_swing) {
    const double m = scene.grains.mass[0];
    const double r = 0.5 * scene.grains.diameter[0];
    const double m_t = m / (1.0 + m * r * r / scene.grains.inertia[0]);
    return force_swing / std::sqrt(scene.law.tangential_stiffness() * m_t);
}

// I/(m R²): 1/2 for a disk, 2/5 for a sphere.
template <int D>
constexpr double inertia_ratio() {
    return D == 2 ? 0.5 : 0.4;
}

const double theta = std::numbers::pi / 6; // the scenes' incline, 30°
const double tolerance = 2e-3;             // see the top of the file

// The acceleration along the incline, fitted once the start (normal settling, tangential spring
// loading) is over, against the rolling or the sliding value as Coulomb's condition decides.
template <int D>
void check_incline(double friction) {
    const std::string file = D == 2 ? "incline/incline_2d.toml" : "incline/incline_3d.toml";
    const Scene<D> scene = load<D>(file, {"law.friction=" + std::to_string(friction)});
    const double g = scene.gravity.norm();
    const double k = inertia_ratio<D>();
    const bool rolls = std::tan(theta) < friction * (1.0 + 1.0 / k);
    const double expected = rolls ? g * std::sin(theta) / (1.0 + k)
                                  : g * (std::sin(theta) - friction * std::cos(theta));
    const std::vector<Sample> samples = trajectory(scene);
    const Line fit = fit_samples(samples, 0.5, scene.duration);
    INFO(D << "D, μ = " << friction << (rolls ? ", rolling" : ", sliding") << ": acceleration "
           << fit.slope << ", expected " << expected);
    CHECK(relative_error(fit.slope, expected) < tolerance);
    const Line slip = fit_samples(samples, 0.5, scene.duration, /*slip=*/true);
    if (rolls) {
        // The contact point stays put on average; it swings with the spring loaded from 0 to
        // the rolling friction m g sin θ/(1 + m R²/I) at the start (or less, if it slipped).
        const double t_mid = 0.5 * (0.5 + scene.duration);
        CHECK(std::abs(slip.intercept + slip.slope * t_mid) < tolerance * expected * t_mid);
        CHECK(std::abs(slip.slope) < tolerance * expected);
        const double m = scene.grains.mass[0];
        CHECK(largest_slip(samples, 0.5, scene.duration) <=
              1.01 * slip_amplitude(scene, m * g * std::sin(theta) / (1.0 + 1.0 / k)));
    } else {
        // The slip grows at the rate g sin θ − μ g cos θ (1 + m R²/I) > 0.
        const double slip_rate =
            g * (std::sin(theta) - friction * std::cos(theta) * (1.0 + 1.0 / k));
        CHECK(std::abs(slip.slope - slip_rate) < tolerance * g * std::sin(theta));
    }
}

// A grain launched sliding at v0 without spin on a flat wall: the velocity falls as
// v0 − μ g t while the spin rises, until rolling at t_roll = v0/(μ g (1 + m R²/I)),
// v_roll = v0 − μ g t_roll. Both come from the intersection of a line fitted to the sliding
// phase and one fitted to the rolling phase (each away from the transition by 20 % of t_roll).
template <int D>
void check_launch() {
    const Scene<D> scene = load<D>(D == 2 ? "incline/launch_2d.toml" : "incline/launch_3d.toml");
    const double g = scene.gravity.norm(), mu = scene.law.friction;
    const double v0 = scene.initial.velocity[0].x();
    const double t_roll = v0 / (mu * g * (1.0 + 1.0 / inertia_ratio<D>()));
    const double v_roll = v0 - mu * g * t_roll;
    const std::vector<Sample> samples = trajectory(scene);
    const Line sliding = fit_samples(samples, 0.1 * t_roll, 0.8 * t_roll);
    const Line rolling = fit_samples(samples, 1.2 * t_roll, scene.duration);
    const double t = (rolling.intercept - sliding.intercept) / (sliding.slope - rolling.slope);
    const double v = sliding.intercept + sliding.slope * t;
    INFO(D << "D: rolling from t = " << t << " (expected " << t_roll << ") at v = " << v
           << " (expected " << v_roll << "); sliding deceleration " << -sliding.slope
           << ", rolling " << -rolling.slope);
    CHECK(relative_error(-sliding.slope, mu * g) < tolerance);
    CHECK(std::abs(rolling.slope) < tolerance * mu * g);
    CHECK(relative_error(t, t_roll) < tolerance);
    CHECK(relative_error(v, v_roll) < tolerance);
    // Rolling: the contact point stays put on average, and swings with the spring released
    // from the sliding friction μ m g at the transition.
    const Line slip = fit_samples(samples, 1.2 * t_roll, scene.duration, /*slip=*/true);
    CHECK(std::abs(slip.intercept + slip.slope * scene.duration) < tolerance * v_roll);
    CHECK(largest_slip(samples, 1.2 * t_roll, scene.duration) <=
          1.01 * slip_amplitude(scene, mu * scene.grains.mass[0] * g));
}

} // namespace

TEST_CASE("md incline: rolling without slip when tan theta < mu (1 + m R^2 / I)",
          "[solvers][md][validation]") {
    // Well inside, and 10 % inside the rolling condition (tan θ = 0.9 · μ (1 + mR²/I)).
    check_incline<2>(0.5);
    check_incline<3>(0.5);
    check_incline<2>(std::tan(theta) / (0.9 * 3.0));
    check_incline<3>(std::tan(theta) / (0.9 * 3.5));
}

TEST_CASE("md incline: sliding with g (sin theta - mu cos theta) otherwise",
          "[solvers][md][validation]") {
    check_incline<2>(0.1);
    check_incline<3>(0.1);
    check_incline<2>(std::tan(theta) / (1.1 * 3.0));
    check_incline<3>(std::tan(theta) / (1.1 * 3.5));
}

TEST_CASE("md incline: a grain launched sliding starts rolling at t = v0 / (mu g (1 + m R^2/I))",
          "[solvers][md][validation]") {
    check_launch<2>();
    check_launch<3>();
}
