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

// The range of the relative e_N error of two equal grains (equal_2d/3d.toml) at e_N = e and
// Δt = τ_c/steps as the contact start moves across one step, over `phases` phases.
struct ErrorRange {
    double lo = 1.0, hi = -1.0;
    double spread() const { return hi - lo; }
    double largest() const { return std::max(-lo, hi); }
};
template <int D>
ErrorRange phase_errors(double e, double steps, int phases) {
    const std::string file = D == 2 ? "collision/equal_2d.toml" : "collision/equal_3d.toml";
    const Scene<D> base = load<D>(file);
    const double dt = duration_of(base.grains.mass[0] / 2, base.law.kn, e) / steps;
    const char* tail = D == 2 ? ", 0.0]" : ", 0.0, 0.0]";
    ErrorRange r;
    for (int p = 0; p < phases; ++p) {
        char timestep[64], position[96];
        std::snprintf(timestep, sizeof timestep, "md.timestep=%.17g", dt);
        std::snprintf(position, sizeof position, "grain.1.position=[%.17g%s",
                      0.5 + 100.0 * dt + dt * p / phases, tail);
        const std::string first = std::string("grain.0.position=[-0.5") + tail;
        const LinearImpact<D> impact =
            measure_impact(load<D>(file, {timestep, restitution_override(e), first, position}));
        r.lo = std::min(r.lo, impact.restitution / e - 1.0);
        r.hi = std::max(r.hi, impact.restitution / e - 1.0);
    }
    return r;
}

// The dashpot force α_N ḣ jumps from 0 to α_N u where the contact starts and back to 0 where it
// ends; sampled as it is, the impulse would be off by α_N u (φ − 1/2) Δt at each end, φ the
// fraction of the step at which the contact starts (or ends): a first-order error of e_N, over
// [−1.6 %, +1.3 %] at τ_c/Δt = 50.5, e_N = 0.5, as the start moves across one step. md gives the
// dashpot its window's impulse at the end samples (laws/linear_dashpot.hpp): the error is then
// second order at every phase (validation/md/collision/README.md). The 0.5 % at 16 phases
// of the contact start, τ_c/Δt = 50.5 (the most the automatic step gives any pair), 2D and 3D.
// Measured: largest |error| 0.35 % for e_N = 0.1, 0.16 % for 0.5, 0.064 % for 0.9, 0.048 % for 1.
TEST_CASE("md collision: e_N within 0.5 % whatever the phase of the contact start",
          "[solvers][md][validation]") {
    for (double e : restitutions) {
        const ErrorRange r2 = phase_errors<2>(e, 50.5, 16);
        const ErrorRange r3 = phase_errors<3>(e, 50.5, 16);
        INFO("e_N = " << e << ": error in [" << r2.lo << ", " << r2.hi << "] (2D), [" << r3.lo
                      << ", " << r3.hi << "] (3D)");
        CHECK(r2.largest() < 5e-3);
        CHECK(r3.largest() < 5e-3);
    }
}

// Velocity Verlet is second order for a smooth force; the contact force is continuous in its
// elastic part only (the kink of k_n h⁺ costs O(Δt²)), and the dashpot's window makes its
// impulse exact to O(Δt²) at both ends of a contact whatever their phases. The error of e_N is
// then C(φ) Δt², with a coefficient that depends on where the contact starts and ends between
// steps (for e_N = 0.5 at τ_c/50.5 from −1.6e-3 to −3.1e-4), so that its envelope over the
// phases — the largest |error| over 16 phases — is what falls by 4 when Δt halves (τ_c/50.5 to
// τ_c/100.5, whole steps apart from half a step, as the automatic step of a second pair kind
// may be; (100.5/50.5)² = 3.96): measured 3.9 in 2D and 3D. The band [3.5, 4.5] allows the next
// order, O(ω₀Δt) ≈ 6 %, and the sampling of the envelope's extreme (it sits next to the jump where
// the start crosses a sample: 16 phases find it to a few per cent).
TEST_CASE("md collision: the e_N error is second order in the time step at every phase",
          "[solvers][md][validation]") {
    auto ratio = [&]<int D>() {
        const ErrorRange coarse = phase_errors<D>(0.5, 50.5, 16);
        const ErrorRange fine = phase_errors<D>(0.5, 100.5, 16);
        INFO(D << "D: largest e_N error " << coarse.largest() << " at τ_c/50.5, " << fine.largest()
               << " at τ_c/100.5");
        CHECK(coarse.largest() < 2e-3);
        CHECK(coarse.largest() / fine.largest() > 3.5);
        CHECK(coarse.largest() / fine.largest() < 4.5);
    };
    ratio.template operator()<2>();
    ratio.template operator()<3>();
}

// The table of validation/md/collision/README.md: the range of the e_N error as the contact
// start moves across one step (64 phases), at whole and half-integer τ_c/Δt. Its assertions
// say what the table shows: for e_N = 0.5 (the dashpot's window) and for e_N = 1 (no dashpot:
// the kink of k_n h⁺) the range falls by 4 when Δt halves (second order; the dashpot sampled
// as it is made it first order, 2). Bands ±20 %: the 64 phases sample the extremes to ≈ 1 %, and
// the next order adds O(ω₀Δt) ≈ 6 %.
TEST_CASE("md collision: e_N error over the phases of the contact start (long)", "[.][long][md]") {
    auto spread = [](double e, double steps, bool print) {
        const ErrorRange r = phase_errors<2>(e, steps, 64);
        if (print) {
            std::printf("e_N = %.1f, τ_c/Δt = %6.1f: e_N error in [%+.2e, %+.2e]\n", e, steps, r.lo,
                        r.hi);
        }
        return r.spread();
    };
    for (double e : {1.0, 0.9, 0.5, 0.1}) {
        for (double steps : {50.0, 50.5, 100.0, 100.5, 200.0, 200.5}) {
            spread(e, steps, true);
        }
    }
    const double damped = spread(0.5, 50.5, false) / spread(0.5, 100.5, false);
    const double elastic = spread(1.0, 50.5, false) / spread(1.0, 100.5, false);
    CHECK(damped > 3.2);
    CHECK(damped < 4.8);
    CHECK(elastic > 3.2);
    CHECK(elastic < 4.8);
}

// The Hertz dashpot α h^{1/4} ḣ vanishes at both ends of a contact and md samples it as it is
// (docs/theory/linear-dashpot.md): the range of its e_N error over 64 phases of the contact
// start, Chung & Ooi's test 3 sphere on a wall (validation/md/chung_ooi/test3_al_oxide.toml), at
// τ_c/Δt = 50.5 and 100.5, for the table of validation/md/collision/README.md. Its end errors
// are O(Δt^{5/4}) (the impulse a sample misses at an end, α h^{1/4} u Δt with h ≈ uΔt): the
// range falls by 2^{5/4} ≈ 2.4 when Δt halves once asymptotic; measured 1.3 (e = 0.9), 1.8
// (0.5), 2.3 (0.1) — not yet there at e = 0.9 — asserted > 1.15: it converges. The spread
// (2.0 % at e = 0.1, τ_c/50.5) is above the 0.5 %, which the issue asks of the linear law
// only; see the README's section on it.
TEST_CASE("md collision: Hertz e_N error over the phases of the contact start (long)",
          "[.][long][md]") {
    const std::string file = "chung_ooi/test3_al_oxide.toml";
    auto spread = [&](double e, double steps) {
        const std::vector<std::string> base = {restitution_override(e),
                                               "md.timestep_fraction=" + std::to_string(1 / steps)};
        const Scene<3> probe = load<3>(file, base);
        const double dt = MolecularDynamics<3>(probe).model().timestep;
        const double speed = -probe.initial.velocity[0].z();
        double lo = 1.0, hi = -1.0;
        for (int p = 0; p < 64; ++p) {
            char position[96];
            std::snprintf(position, sizeof position, "grain.0.position=[0.0, 0.0, %.17g]",
                          probe.initial.position[0].z() + speed * dt * p / 64.0);
            std::vector<std::string> o = base;
            o.push_back(position);
            const LinearImpact<3> r = measure_impact(load<3>(file, o));
            lo = std::min(lo, r.restitution / e - 1.0);
            hi = std::max(hi, r.restitution / e - 1.0);
        }
        std::printf("Hertz, e_N = %.1f, τ_c/Δt = %6.1f: e_N error in [%+.2e, %+.2e]\n", e, steps,
                    lo, hi);
        return hi - lo;
    };
    for (double e : {0.9, 0.5, 0.1}) {
        const double coarse = spread(e, 50.5), fine = spread(e, 100.5);
        CHECK(coarse / fine > 1.15);
    }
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
        const double undamped = std::numbers::pi * std::sqrt(m_star / scene.law.kn);
        CHECK(md.model().collision_time == Approx(undamped).epsilon(1e-12));
        // τ_c/50, lowered to divide the output interval (core/step_grid.hpp).
        CHECK(md.model().timestep ==
              scene.output_interval / std::ceil(scene.output_interval / (undamped / 50)));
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
