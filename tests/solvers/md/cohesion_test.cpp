// validation/md/cohesion: the 2D cohesion model F = K_N h − γ √(d* h) of md against its
// equilibrium overlap h_0 = d* (γ/K_N)² and its tensile strength F_0 = γ² d* / (4 K_N)
// (PHYSICS.md §1; validation/md/cohesion/README.md).
#include "tests/solvers/md/md_validation_support.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>

using namespace grains;
using namespace grains::md_validation;

namespace {

// The overlap of grain 0 with grain 1, or with wall 0 when the scene has one grain.
double overlap(const Scene<2>& scene, const State<2>& s) {
    return scene.grain_count() == 1 ? wall_overlap(scene, s, 0, 0) : pair_overlap(scene, s, 0, 1);
}

// A pair at rest overlapping by h_0/2 settles to h_0. The damped oscillation about h_0 (linear
// stiffness K_N/2 there, damping ratio ζ√2 ≈ 0.30 for e_N = 0.5) decays as e^{−ζ√2 ω t}, by
// e^{−24} (wall, m* = m) to e^{−35} (equal disks) over the run; the discrete equilibrium is exact
// (the force vanishes at h_0 whatever Δt), so h ends at h_0 to round-off: asserted to 1e-9
// relative. The velocities are asserted below 1e-9 of the initial oscillation's speed scale h_0 ω.
void check_settle(const std::string& file, double d_star) {
    const Scene<2> scene = load<2>(file);
    const double h0 = d_star * std::pow(scene.law.cohesion / scene.law.kn, 2);
    MolecularDynamics<2> md(scene);
    State<2> s = scene.initial;
    md.start(s);
    const double h_start = overlap(scene, s);
    md.advance(s, scene.duration);
    const double h = overlap(scene, s);
    INFO(file << ": h_0 = " << h0 << ", start " << h_start << ", end " << h);
    CHECK(h_start == Approx(0.5 * h0).epsilon(1e-6));
    CHECK(relative_error(h, h0) < 1e-9);
    const double speed_scale = h0 * std::sqrt(scene.law.kn / scene.grains.mass[0]);
    for (const Vec<2>& v : s.velocity) {
        CHECK(v.norm() < 1e-9 * speed_scale);
    }
}

// F_0 = γ² d / (4 K_N) for the pull scenes (d* = d = 1).
double tensile_strength(const Scene<2>& scene) {
    return scene.law.cohesion * scene.law.cohesion / (4.0 * scene.law.kn);
}

// pull.toml with the load m g = fraction · F_0 on the free grain 1, run to its end.
struct Pull {
    bool held = true;         // the contact lasted the whole run
    double overlap = 0.0;     // at the end
    double tension = 0.0;     // −f·n at the end (0 once open)
    double strength = 0.0;    // F_0
    double load = 0.0;        // m g
    double stable_root = 0.0; // overlap of the stable equilibrium under the load (if any)
};

Pull pull(double fraction) {
    const Scene<2> probe = load<2>("cohesion/pull.toml");
    Pull r;
    r.strength = tensile_strength(probe);
    r.load = fraction * r.strength;
    char gravity[96];
    std::snprintf(gravity, sizeof gravity, "gravity=[%.17g, 0.0]", r.load / probe.grains.mass[1]);
    const Scene<2> scene = load<2>("cohesion/pull.toml", {gravity});
    // K_N s² − γ √d s + F = 0 with s = √h: the stable root is the larger one.
    const double kn = scene.law.kn, gamma = scene.law.cohesion;
    const double discriminant = gamma * gamma - 4.0 * kn * r.load;
    if (discriminant >= 0.0) {
        r.stable_root = std::pow((gamma + std::sqrt(discriminant)) / (2.0 * kn), 2);
    }
    MolecularDynamics<2> md(scene);
    State<2> s = scene.initial;
    md.start(s);
    FrameContacts<2> frame;
    while (s.time < scene.duration - 0.5 * md.model().timestep) {
        step_once(md, s);
        md.contacts(s, frame);
        r.held = r.held && frame.size() == 1;
    }
    r.overlap = pair_overlap(scene, s, 0, 1);
    r.tension = frame.size() == 1 ? -frame.force[0].dot(frame.normal[0]) : 0.0;
    return r;
}

// stretch.toml with the end grain C moving away at `speed`: the largest tension of either bond
// and when it occurs.
struct Stretch {
    double largest_tension = 0.0;
    double time = 0.0;
    double strength = 0.0;      // F_0
    double viscous = 0.0;       // α_N V/2
    double expected_time = 0.0; // 2 (h_0 − h_0/4) / V
};

Stretch stretch(double speed) {
    char velocity[96];
    std::snprintf(velocity, sizeof velocity, "grain.2.velocity=[%.17g, 0.0]", speed);
    const Scene<2> probe = load<2>("cohesion/stretch.toml");
    const double h0 = std::pow(probe.law.cohesion / probe.law.kn, 2);
    Stretch r;
    r.strength = tensile_strength(probe);
    r.expected_time = 2.0 * 0.75 * h0 / speed;
    const Scene<2> scene = load<2>("cohesion/stretch.toml",
                                   {velocity, "duration=" + std::to_string(1.2 * r.expected_time)});
    const double zeta = -std::log(0.5) / std::sqrt(std::numbers::pi * std::numbers::pi +
                                                   std::log(0.5) * std::log(0.5));
    r.viscous = 2.0 * zeta * std::sqrt(scene.grains.mass[1] * scene.law.kn) * speed / 2.0;
    MolecularDynamics<2> md(scene);
    State<2> s = scene.initial;
    md.start(s);
    FrameContacts<2> frame;
    while (s.time < scene.duration - 0.5 * md.model().timestep) {
        step_once(md, s);
        md.contacts(s, frame);
        for (std::size_t c = 0; c < frame.size(); ++c) {
            const double tension = -frame.force[c].dot(frame.normal[c]);
            if (tension > r.largest_tension) {
                r.largest_tension = tension;
                r.time = s.time;
            }
        }
    }
    return r;
}

} // namespace

TEST_CASE("md cohesion: a pair at rest settles to h_0 = d* (gamma/K_N)^2",
          "[solvers][md][validation]") {
    check_settle("cohesion/settle_pair.toml", 1.0);
    check_settle("cohesion/settle_unequal.toml", 2.0 * 1.0 * 2.0 / (1.0 + 2.0));
    check_settle("cohesion/settle_wall.toml", 2.0);
}

// Under a constant load just below F_0 the bond holds, at the stable root of
// K_N h − γ √(d h) = −F; just above, no equilibrium exists and the disk leaves: ±1 % brackets
// F_0 (and the closed form) to 1 %. The disk creeps to the root: the tangent stiffness there is
// only k_s = K_N (1 − 1/(1 + √0.01)) = K_N/11 and the critical dashpot (α_N = 2√(m K_N)) makes
// the slow mode decay as e^{−5.3 t}; after the run's 4 time units the offset left is ≈ 1e-9 of
// h: asserted to 1e-6 (the discrete equilibrium itself is exact: the force vanishes there
// whatever Δt).
TEST_CASE("md cohesion: a bond holds a load of 0.99 F_0 and breaks under 1.01 F_0",
          "[solvers][md][validation]") {
    const Pull below = pull(0.99);
    INFO("0.99 F_0: overlap " << below.overlap << ", stable root " << below.stable_root
                              << ", tension " << below.tension << ", load " << below.load);
    CHECK(below.held);
    CHECK(relative_error(below.overlap, below.stable_root) < 1e-6);
    CHECK(relative_error(below.tension, below.load) < 1e-6);
    const Pull above = pull(1.01);
    CHECK_FALSE(above.held);
    CHECK(above.overlap < -0.1); // gone: a gap of a tenth of a diameter and growing
}

// Stretched at speed V, each bond of the symmetric chain opens at V/2 and carries
// F = K_N h − γ √(d h) + α_N V/2 (the dashpot's share; B's inertia plays no part at constant
// velocity): the largest tension is F_0 + α_N V/2, reached at h = h_0/4, i.e. at
// t = 2 (h_0 − h_0/4)/V. Asserted to 1e-4 F_0 at two speeds (the start transient, an
// oscillation of ≈ (V/2)/ω₀ in h, is damped by e^{−50} before the peak; measured agreement
// 1e-6); the excess over F_0 falls with V as the dashpot says.
TEST_CASE("md cohesion: the largest tension of a bond stretched slowly is F_0 plus the dashpot",
          "[solvers][md][validation]") {
    for (double speed : {1e-4, 2.5e-5}) {
        const Stretch r = stretch(speed);
        INFO("V = " << speed << ": largest tension " << r.largest_tension << " at t = " << r.time
                    << "; F_0 = " << r.strength << ", α_N V/2 = " << r.viscous);
        CHECK(std::abs(r.largest_tension - (r.strength + r.viscous)) < 1e-4 * r.strength);
        CHECK(relative_error(r.time, r.expected_time) < 1e-2);
    }
}
