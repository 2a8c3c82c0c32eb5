#pragma once
// The model md implements, for a sphere striking a wall in a plane, written as an ODE and
// integrated independently of md (no neighbour search, contact network, spring transport or
// Verlet stepping): the reference that the sticking branches of tests 4–6 are checked against,
// so that what differs from the published curves is the model, not its integration.
//
// Sphere of mass m, inertia I, radius R; overlap h, tangential velocity v of the centre, spin ω
// in the rolling sense (ω > 0 rolls the sphere towards +t), lever arm a = R − h/2 (md's), contact
// point velocity u = v − a ω; F the tangential spring force on the wall (on the sphere: −F):
//     m ḧ = −(k_n h^{3/2} + c √(m k_n) h^{1/4} ḣ)                 Hertz with Tsuji damping
//     m v̇ = −F,    I ω̇ = a F                                        rigid-body motion
//     Ḟ  = k_t √h u          while |F| < μ k_n h^{3/2}               Mindlin no-slip stiffness
//     Ḟ  = s μ d(k_n h^{3/2})/dt, s = sign F, when |F| = μ k_n h^{3/2} and s k_t √h u exceeds
//          that rate                                                 sliding on Coulomb's cap
// from h = 0, ḣ = v_n, F = 0 until h returns to 0. Classical RK4 with the rate law above, |F|
// clamped to the cap after each step and in the accelerations of every stage; the stick–slip
// switches make it first order there, so the step is small (dt = t_c / 40000 by default, t_c
// the undamped Hertz duration): the plotted values change by < 10⁻⁶ when the step is halved.
#include <algorithm>
#include <cmath>

namespace grains::chung_ooi {

struct PlanarImpactModel {
    double mass = 0.0;                 // m (kg)
    double inertia = 0.0;              // I (kg m²)
    double radius = 0.0;               // R (m)
    double normal_stiffness = 0.0;     // k_n = (4/3) E* √R* (N m^{-3/2})
    double tangential_stiffness = 0.0; // k_t = 8 G* √R* (N m^{-3/2}): dF/dδ = k_t √h
    double damping = 0.0;              // c of laws/hertz_damping.hpp
    double friction = 0.0;             // μ
    // Not in md: a tangential dashpot γ_t √(m k_t √h) u added to the spring force, the sum
    // bounded by Coulomb's cap — the form of EDEM's Hertz–Mindlin, with γ_t = 2 √(5/6) |ln e| /
    // √(ln²e + π²) — to show how much the sticking branch owes to the tangential model.
    double tangential_damping = 0.0; // γ_t
};

struct PlanarImpactResult {
    double normal_velocity = 0.0;     // ḣ at separation (< 0: leaving)
    double tangential_velocity = 0.0; // v after
    double spin = 0.0;                // ω after (rolling sense)
};

// normal_speed > 0 is the approach speed; tangential_velocity and spin the initial v and ω.
inline PlanarImpactResult integrate_planar_impact(const PlanarImpactModel& p, double normal_speed,
                                                  double tangential_velocity, double spin,
                                                  double duration_estimate,
                                                  int steps_per_duration = 40000) {
    struct Y {
        double h, hd, v, w, f;
    };
    const double alpha = p.damping * std::sqrt(p.mass * p.normal_stiffness);
    auto cap = [&](const Y& y) {
        const double h = std::max(y.h, 0.0);
        return p.friction * p.normal_stiffness * h * std::sqrt(h);
    };
    auto rate = [&](const Y& y) {
        const double h = std::max(y.h, 0.0);
        const double sh = std::sqrt(h);
        const double fn = p.normal_stiffness * h * sh + alpha * std::sqrt(sh) * y.hd;
        const double a = p.radius - 0.5 * h;
        const double u = y.v - a * y.w;
        const double trial = p.tangential_stiffness * sh * u;
        const double cap_rate = p.friction * 1.5 * p.normal_stiffness * sh * y.hd;
        // The stages of a step see the force on the cap even where their F overshoots it.
        const double bound = cap(y);
        const double dashpot =
            p.tangential_damping * std::sqrt(p.mass * p.tangential_stiffness * sh) * u;
        const double f = std::clamp(std::clamp(y.f, -bound, bound) + dashpot, -bound, bound);
        double fd = trial;
        if (std::abs(y.f) >= bound * (1.0 - 1e-12)) {
            const double s = y.f != 0.0 ? (y.f > 0.0 ? 1.0 : -1.0) : (u >= 0.0 ? 1.0 : -1.0);
            if (s * trial > cap_rate) {
                fd = s * cap_rate;
            }
        }
        return Y{y.hd, -fn / p.mass, -f / p.mass, a * f / p.inertia, fd};
    };
    auto axpy = [](const Y& y, double s, const Y& k) {
        return Y{y.h + s * k.h, y.hd + s * k.hd, y.v + s * k.v, y.w + s * k.w, y.f + s * k.f};
    };
    const double dt = duration_estimate / steps_per_duration;
    Y y{0.0, normal_speed, tangential_velocity, spin, 0.0};
    for (long step = 0; step < 1000L * steps_per_duration; ++step) {
        const Y k1 = rate(y);
        const Y k2 = rate(axpy(y, 0.5 * dt, k1));
        const Y k3 = rate(axpy(y, 0.5 * dt, k2));
        const Y k4 = rate(axpy(y, dt, k3));
        Y next{y.h + dt / 6 * (k1.h + 2 * k2.h + 2 * k3.h + k4.h),
               y.hd + dt / 6 * (k1.hd + 2 * k2.hd + 2 * k3.hd + k4.hd),
               y.v + dt / 6 * (k1.v + 2 * k2.v + 2 * k3.v + k4.v),
               y.w + dt / 6 * (k1.w + 2 * k2.w + 2 * k3.w + k4.w),
               y.f + dt / 6 * (k1.f + 2 * k2.f + 2 * k3.f + k4.f)};
        const double bound = cap(next);
        next.f = std::clamp(next.f, -bound, bound);
        if (step > 0 && next.h <= 0.0) {
            // Separation between y and next: interpolate linearly in h.
            const double s = y.h / (y.h - next.h);
            return {y.hd + s * (next.hd - y.hd), y.v + s * (next.v - y.v),
                    y.w + s * (next.w - y.w)};
        }
        y = next;
    }
    return {y.hd, y.v, y.w};
}

} // namespace grains::chung_ooi
