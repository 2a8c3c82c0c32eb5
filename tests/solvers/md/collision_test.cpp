// validation/md/collision: binary collisions of the linear spring–dashpot against its closed
// forms (restitution, duration), for equal grains, a grain on a wall, unequal grains, and an
// oblique sliding impact that checks the lever arms (validation/md/collision/README.md).
#include "tests/solvers/md/md_validation_support.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <string>
#include <vector>

using namespace grains;
using namespace grains::md_validation;

namespace {

// Closed forms of the linear spring–dashpot with the contact lasting while h > 0, written here
// from PHYSICS.md §1 rather than taken from laws/linear_dashpot.hpp.
double damping_ratio_of(double e) {
    const double l = -std::log(e);
    return l / std::sqrt(std::numbers::pi * std::numbers::pi + l * l);
}
double duration_of(double m_star, double kn, double e) {
    const double zeta = damping_ratio_of(e);
    return std::numbers::pi / (std::sqrt(kn / m_star) * std::sqrt(1.0 - zeta * zeta));
}

// A binary impact as measured from the trajectory: the contact starts and ends where the
// overlap h, linear between two steps, crosses 0; e_N is the ratio of the relative normal
// velocities after and before.
template <int D>
struct LinearImpact {
    double timestep = 0.0;
    double reduced_mass = 0.0;
    double start = 0.0;
    double end = 0.0;
    double restitution = 0.0;
    State<D> before; // initial state
    State<D> after;  // two steps after the end of the contact
    double duration() const { return end - start; }
};

// Impact of grain 0 on body 1: grain 1, or wall 0 when the scene has one grain.
template <int D>
LinearImpact<D> measure_impact(const Scene<D>& scene) {
    const bool wall = scene.grain_count() == 1;
    LinearImpact<D> r;
    const double m0 = scene.grains.mass[0];
    r.reduced_mass = wall ? m0 : m0 * scene.grains.mass[1] / (m0 + scene.grains.mass[1]);
    MolecularDynamics<D> md(scene);
    r.timestep = md.model().timestep;
    State<D> s = scene.initial;
    md.start(s);
    r.before = s;
    auto overlap = [&](const State<D>& st) {
        return wall ? wall_overlap(scene, st, 0, 0) : pair_overlap(scene, st, 0, 1);
    };
    // Relative normal velocity of body 1 with respect to grain 0 (the normal from 0 to 1).
    auto normal_velocity = [&](const State<D>& st) {
        if (wall) {
            return (scene.walls[0].velocity - st.velocity[0]).dot(-scene.walls[0].normal);
        }
        const Vec<D> n = (st.position[1] - st.position[0]).normalized();
        return (st.velocity[1] - st.velocity[0]).dot(n);
    };
    double h_previous = overlap(s);
    REQUIRE(h_previous < 0.0);
    bool touching = false;
    int after_end = -1;
    for (int k = 0; k < 1000000 && after_end < 2; ++k) {
        const double t_previous = s.time;
        step_once(md, s);
        const double h = overlap(s);
        if (!touching && h > 0.0) {
            touching = true;
            r.start = t_previous + r.timestep * (-h_previous) / (h - h_previous);
        } else if (touching && after_end < 0 && h <= 0.0) {
            r.end = t_previous + r.timestep * h_previous / (h_previous - h);
            after_end = 0;
        } else if (after_end >= 0) {
            ++after_end;
        }
        h_previous = h;
    }
    REQUIRE(after_end == 2);
    r.after = s;
    r.restitution = -normal_velocity(r.after) / normal_velocity(r.before);
    return r;
}

// Σ m v and Σ (x × m v + I ω) (the angular momentum's z component in 2D).
template <int D>
Vec<D> momentum(const Scene<D>& scene, const State<D>& s) {
    Vec<D> p = Vec<D>::Zero();
    for (std::size_t i = 0; i < s.size(); ++i) {
        p += scene.grains.mass[i] * s.velocity[i];
    }
    return p;
}
template <int D>
Spin<D> angular_momentum(const Scene<D>& scene, const State<D>& s) {
    Spin<D> l = zero_spin<D>();
    for (std::size_t i = 0; i < s.size(); ++i) {
        l += cross(s.position[i], Vec<D>(scene.grains.mass[i] * s.velocity[i])) +
             scene.grains.inertia[i] * s.angular_velocity[i];
    }
    return l;
}

// Overrides that give Δt = τ_c(pair 0–1)/steps and put grain 1 (on the x axis, approaching
// grain 0) where the contact starts exactly half-way between steps 100 and 101.
template <int D>
std::vector<std::string> mid_step_start(const Scene<D>& scene, double steps) {
    const double m0 = scene.grains.mass[0], m1 = scene.grains.mass[1];
    const double dt = duration_of(m0 * m1 / (m0 + m1), scene.law.kn, scene.law.restitution) / steps;
    const double un = (scene.initial.velocity[0] - scene.initial.velocity[1]).x();
    const double x1 = scene.initial.position[0].x() +
                      0.5 * (scene.grains.diameter[0] + scene.grains.diameter[1]) + 100.5 * dt * un;
    char timestep[64], position[96];
    std::snprintf(timestep, sizeof timestep, "md.timestep=%.17g", dt);
    std::snprintf(position, sizeof position, "grain.1.position=[%.17g%s]", x1,
                  D == 2 ? ", 0.0" : ", 0.0, 0.0");
    return {timestep, position};
}

std::string restitution_override(double e) {
    return "law.restitution=" + std::to_string(e);
}

// e_N and τ_c of one scene against the closed forms. Tolerance 0.5 % (the issue's): at
// τ_c/Δt = 50 the measured errors are below 0.25 % (validation/md/collision/README.md).
template <int D>
void check_closed_forms(const Scene<D>& scene) {
    const LinearImpact<D> r = measure_impact(scene);
    const double e = scene.law.restitution;
    const double tau = duration_of(r.reduced_mass, scene.law.kn, e);
    INFO("e_N = " << e << ", measured " << r.restitution << "; τ_c = " << tau << ", measured "
                  << r.duration() << ", Δt = τ_c/" << tau / r.timestep);
    CHECK(relative_error(r.restitution, e) < 5e-3);
    CHECK(relative_error(r.duration(), tau) < 5e-3);
}

const double restitutions[] = {1.0, 0.9, 0.5, 0.1};

} // namespace

TEST_CASE("md collision: two equal grains, e_N and tau_c within 0.5 % of the closed forms",
          "[solvers][md][validation]") {
    for (double e : restitutions) {
        check_closed_forms(load<2>("collision/equal_2d.toml", {restitution_override(e)}));
        check_closed_forms(load<3>("collision/equal_3d.toml", {restitution_override(e)}));
    }
}

TEST_CASE("md collision: a grain on a wall, m* = m", "[solvers][md][validation]") {
    for (double e : restitutions) {
        check_closed_forms(load<2>("collision/wall_2d.toml", {restitution_override(e)}));
        check_closed_forms(load<3>("collision/wall_3d.toml", {restitution_override(e)}));
    }
}

// The automatic Δt is τ_c/50 of the lightest pair kind (m_min/2), not of this pair, and md's e_N
// has a first-order error that depends on where the contact starts and ends between steps (the
// known-defect case below). To check the pair's m* apart from that error, Δt is set to
// τ_c(pair)/50 and the contact starts half-way between two steps, where the first-order error
// vanishes (and, the contact lasting a whole number of steps, ends half-way too).
TEST_CASE("md collision: unequal grains, the pair's reduced mass", "[solvers][md][validation]") {
    for (double e : restitutions) {
        std::vector<std::string> o2 =
            mid_step_start(load<2>("collision/unequal_2d.toml", {restitution_override(e)}), 50.0);
        o2.push_back(restitution_override(e));
        check_closed_forms(load<2>("collision/unequal_2d.toml", o2));
        std::vector<std::string> o3 =
            mid_step_start(load<3>("collision/unequal_3d.toml", {restitution_override(e)}), 50.0);
        o3.push_back(restitution_override(e));
        check_closed_forms(load<3>("collision/unequal_3d.toml", o3));
    }
}

// A sliding impact of grains of radii R_0 = 1/2 and R_1 = 1, normal along x half-way through
// the contact, slip along y: the friction force is μ k_n h along −y on grain 1 (and +y on
// grain 0) during the whole contact, so
//   J_t = μ ∫ k_n h dt = μ J_n = 2 μ m* u_n        (e_N = 1: no dashpot term in J_n)
//   Δv_0,y = +J_t/m_0,  Δv_1,y = −J_t/m_1,  I_0 Δω_0 = a_0 J_t,  I_1 Δω_1 = a_1 J_t  (ω about z)
// with lever arms a_i = R_i − h/2. Tolerances: J_t to 1e-3 (measured 1e-4: the O(Δt²) error of
// the impulse; the normal turns from −5e-5 to +5e-5 rad, whose effect on the y impulse cancels
// to first order); the ratio of the two torques' impulses a_0/a_1 = R_0/R_1 to 1e-4 (it differs
// from R_0/R_1 by h_max/(2R) ≈ 3e-5 at most; measured 1e-5); momentum and angular momentum to
// round-off (each step's force pair is equal and opposite, and a_0 + a_1 = |ℓ|: the torques
// balance the moment of the pair of forces exactly).
template <int D>
void check_oblique(const Scene<D>& scene) {
    const LinearImpact<D> r = measure_impact(scene);
    const State<D>& a = r.before;
    const State<D>& b = r.after;
    const double m0 = scene.grains.mass[0], m1 = scene.grains.mass[1];
    const double m_star = m0 * m1 / (m0 + m1);
    const double un = -(a.velocity[1] - a.velocity[0]).x();
    const double jt = 2.0 * scene.law.friction * m_star * un;
    auto spin_z = [](const Spin<D>& w) {
        if constexpr (D == 2) {
            return w;
        } else {
            return w.z();
        }
    };
    const double r0 = 0.5 * scene.grains.diameter[0], r1 = 0.5 * scene.grains.diameter[1];
    const double l0 = scene.grains.inertia[0] * spin_z(b.angular_velocity[0]);
    const double l1 = scene.grains.inertia[1] * spin_z(b.angular_velocity[1]);
    INFO("J_t = " << jt << ", grain 0: " << l0 / r0 << ", grain 1: " << l1 / r1);
    CHECK(relative_error(l0 / r0, jt) < 1e-3);
    CHECK(relative_error(l1 / r1, jt) < 1e-3);
    CHECK(relative_error((l0 / r0) / (l1 / r1), 1.0) < 1e-4);
    CHECK(relative_error(m0 * (b.velocity[0].y() - a.velocity[0].y()), jt) < 1e-3);
    CHECK(relative_error(-m1 * (b.velocity[1].y() - a.velocity[1].y()), jt) < 1e-3);
    // Still sliding at the end: the slip has only slowed down.
    CHECK((b.velocity[1] - b.velocity[0]).y() - spin_z(b.angular_velocity[1]) * r1 -
              spin_z(b.angular_velocity[0]) * r0 >
          0.5);
    // Round-off: a few ulps of the largest term a step, over ≈ 170 steps (measured: exactly 0).
    const double p_scale = m0 * a.velocity[0].norm() + m1 * a.velocity[1].norm();
    CHECK((momentum(scene, b) - momentum(scene, a)).norm() < 1e-13 * p_scale);
    const double l_scale = p_scale * 2.0 + std::abs(l0) + std::abs(l1);
    if constexpr (D == 2) {
        CHECK(std::abs(angular_momentum(scene, b) - angular_momentum(scene, a)) < 1e-13 * l_scale);
    } else {
        CHECK((angular_momentum(scene, b) - angular_momentum(scene, a)).norm() < 1e-13 * l_scale);
    }
}

TEST_CASE("md collision: oblique sliding impact of unequal grains, lever arms",
          "[solvers][md][validation]") {
    check_oblique(load<2>("collision/oblique_2d.toml"));
    check_oblique(load<3>("collision/oblique_3d.toml"));
}

// Velocity Verlet is second order for a smooth force; the contact force is continuous in its
// elastic part only, and the dashpot's switch-on and switch-off errors cancel to first order
// when the contact lasts a whole number of steps with its start where this scene puts it. The
// error of e_N = 0.5 is then C Δt² (1 + O(ω₀Δt)), ω₀Δt = π/50 ≈ 0.06 at τ_c/50: the ratio of
// the errors at τ_c/50 and τ_c/100 is 4 within a few per cent (measured 4.06 in 2D and in 3D);
// the band [3.75, 4.25] is ±6 %, the size of the next-order term.
TEST_CASE("md collision: the e_N error is second order in the time step at tau_c/50",
          "[solvers][md][validation]") {
    auto ratio = [&]<int D>(const std::string& file) {
        const LinearImpact<D> coarse = measure_impact(load<D>(file, {"md.timestep_fraction=0.02"}));
        const LinearImpact<D> fine = measure_impact(load<D>(file, {"md.timestep_fraction=0.01"}));
        const double e = 0.5;
        const double coarse_error = coarse.restitution - e, fine_error = fine.restitution - e;
        INFO(file << ": e_N error " << coarse_error / e << " at τ_c/50, " << fine_error / e
                  << " at τ_c/100");
        CHECK(std::abs(coarse_error / e) < 2e-3);
        CHECK(coarse_error / fine_error > 3.75);
        CHECK(coarse_error / fine_error < 4.25);
    };
    ratio.template operator()<2>("collision/equal_2d.toml");
    ratio.template operator()<3>("collision/equal_3d.toml");
}

// Known defect of md (validation/md/collision/README.md): the dashpot force α_N ḣ jumps from 0
// to α_N u at the first step in contact and back to 0 after the last, and velocity Verlet
// applies each step's force over a whole step: the impulse is off by α_N u (φ − 1/2) Δt, φ the
// fraction of the step at which the contact starts (or ends). The error of e_N is first order
// in Δt; at τ_c/Δt = 50.5, e_N = 0.5, it ranges over [−1.6 %, +1.3 %] as the start moves
// across one step. This case asks for the 0.5 % at every phase; it fails while md has
// the defect ([!shouldfail]: Catch2 reports it as passing while it fails, and as failing once
// md is fixed, so that the tag is then removed).
TEST_CASE("md collision: e_N within 0.5 % whatever the phase of the contact start (known "
          "defect)",
          "[solvers][md][validation][!shouldfail]") {
    const Scene<2> base = load<2>("collision/equal_2d.toml");
    const double m_star = base.grains.mass[0] / 2;
    const double dt = duration_of(m_star, base.law.kn, base.law.restitution) / 50.5;
    char timestep[64];
    std::snprintf(timestep, sizeof timestep, "md.timestep=%.17g", dt);
    double worst = 0.0;
    for (int k = 0; k < 16; ++k) {
        char position[96];
        std::snprintf(position, sizeof position, "grain.1.position=[%.17g, 0.0]",
                      0.5 + 100.0 * dt + dt * k / 16.0);
        const LinearImpact<2> r = measure_impact(load<2>(
            "collision/equal_2d.toml", {timestep, "grain.0.position=[-0.5, 0.0]", position}));
        worst = std::max(worst, relative_error(r.restitution, 0.5));
    }
    INFO("largest e_N error over the phases of the contact start: " << worst);
    CHECK(worst < 5e-3);
}

// The table of validation/md/collision/README.md: the range of the e_N error as the contact
// start moves across one step (64 phases), at whole and half-integer τ_c/Δt. Its assertions
// say what the table shows: for e_N = 0.5 the range halves when Δt halves (first order, the
// dashpot's switch-on and switch-off); for e_N = 1 (no dashpot) it falls by 4 (second order,
// the kink of k_n h⁺). Bands ±20 %: the 64 phases sample the extremes to ≈ 1 %, and the next
// order adds O(ω₀Δt) ≈ 6 %.
TEST_CASE("md collision: e_N error over the phases of the contact start (long)", "[.][long][md]") {
    auto spread = [](double e, double steps, bool print) {
        const Scene<2> base = load<2>("collision/equal_2d.toml");
        const double tau = duration_of(base.grains.mass[0] / 2, base.law.kn, e);
        const double dt = tau / steps;
        double lo = 1.0, hi = -1.0;
        for (int p = 0; p < 64; ++p) {
            char timestep[64], position[96];
            std::snprintf(timestep, sizeof timestep, "md.timestep=%.17g", dt);
            std::snprintf(position, sizeof position, "grain.1.position=[%.17g, 0.0]",
                          0.5 + 100.0 * dt + dt * p / 64.0);
            const LinearImpact<2> r = measure_impact(
                load<2>("collision/equal_2d.toml", {timestep, restitution_override(e),
                                                    "grain.0.position=[-0.5, 0.0]", position}));
            lo = std::min(lo, r.restitution / e - 1.0);
            hi = std::max(hi, r.restitution / e - 1.0);
        }
        if (print) {
            std::printf("e_N = %.1f, τ_c/Δt = %6.1f: e_N error in [%+.2e, %+.2e]\n", e, steps, lo,
                        hi);
        }
        return hi - lo;
    };
    for (double e : {1.0, 0.9, 0.5, 0.1}) {
        for (double steps : {50.0, 50.5, 100.0, 100.5, 200.0, 200.5}) {
            spread(e, steps, true);
        }
    }
    const double damped = spread(0.5, 50.5, false) / spread(0.5, 100.5, false);
    const double elastic = spread(1.0, 50.5, false) / spread(1.0, 100.5, false);
    CHECK(damped > 1.6);
    CHECK(damped < 2.4);
    CHECK(elastic > 3.2);
    CHECK(elastic < 4.8);
}

// e_N = 0 makes the dashpot critical (ζ = 1): the damped τ_c is infinite and md steps at
// 1/50 of the undamped π √(m*/k_n). (Regression: k_n/m* − (α_N/2m*)² rounded to a tiny positive
// number for some m*, giving τ_c ≈ 2e6 and a run that diverged at its first step.)
TEST_CASE("md collision: e_N = 0 steps at 1/50 of the undamped collision time",
          "[solvers][md][validation]") {
    auto check = [&]<int D>(const std::string& file) {
        const Scene<D> scene = load<D>(file, {restitution_override(0.0)});
        const bool wall = scene.grain_count() == 1;
        const double m_star = wall ? scene.grains.mass[0] : scene.grains.mass[0] / 2;
        const MolecularDynamics<D> md(scene);
        INFO(file);
        CHECK(md.model().timestep ==
              Approx(std::numbers::pi * std::sqrt(m_star / scene.law.kn) / 50).epsilon(1e-12));
        // The contact, critically damped, never ends by h = 0: after the approach the relative
        // velocity decays as (1 − ω₀t) e^{−ω₀t}; 20 undamped collision times later it is gone.
        MolecularDynamics<D> run(scene);
        State<D> s = scene.initial;
        run.start(s);
        run.advance(s, 0.0123 + 20 * std::numbers::pi * std::sqrt(m_star / scene.law.kn));
        const Vec<D> other = wall ? Vec<D>::Zero() : s.velocity[1];
        CHECK((other - s.velocity[0]).norm() < 1e-3);
    };
    check.template operator()<2>("collision/equal_2d.toml");
    check.template operator()<3>("collision/equal_3d.toml");
    check.template operator()<2>("collision/wall_2d.toml");
    check.template operator()<3>("collision/wall_3d.toml");
}
