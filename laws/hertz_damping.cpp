#include "laws/hertz_damping.hpp"

#include <cmath>
#include <stdexcept>

namespace grains::hertz_damping {

namespace {

struct Phase {
    double x, v;
};

Phase rate(const Phase& p, double c) {
    const double x = p.x > 0.0 ? p.x : 0.0;
    const double root4 = std::sqrt(std::sqrt(x));
    return {p.v, -x * std::sqrt(x) - c * root4 * p.v};
}

} // namespace

double restitution(double c) {
    // The undamped impact lasts τ = 2.943 (x_max = (5/4)^{2/5}); damping lengthens it little.
    // dτ = 5·10⁻⁵ gives e_N to 3·10⁻⁷ (checked against dτ = 10⁻⁵ at c = 0.07 … 1.8).
    constexpr double dt = 5e-5;
    constexpr int max_steps = 2'000'000;
    Phase p{0.0, 1.0};
    for (int step = 0; step < max_steps; ++step) {
        const Phase k1 = rate(p, c);
        const Phase k2 = rate({p.x + 0.5 * dt * k1.x, p.v + 0.5 * dt * k1.v}, c);
        const Phase k3 = rate({p.x + 0.5 * dt * k2.x, p.v + 0.5 * dt * k2.v}, c);
        const Phase k4 = rate({p.x + dt * k3.x, p.v + dt * k3.v}, c);
        const Phase next{p.x + dt / 6.0 * (k1.x + 2 * k2.x + 2 * k3.x + k4.x),
                         p.v + dt / 6.0 * (k1.v + 2 * k2.v + 2 * k3.v + k4.v)};
        if (step > 0 && next.x <= 0.0) {
            // Crossing between p and next: interpolate the velocity linearly in x.
            const double s = p.x / (p.x - next.x);
            return -(p.v + s * (next.v - p.v));
        }
        if (next.v >= 0.0 && next.x < p.x) {
            return 0.0; // stalled inside the contact: the damping holds the grains together
        }
        p = next;
    }
    return 0.0;
}

double coefficient(double e) {
    if (!(e >= min_restitution && e <= 1.0)) {
        throw std::invalid_argument("Hertz damping: restitution must lie in [0.01, 1]");
    }
    if (e == 1.0) {
        return 0.0;
    }
    // Bracket, then regula falsi with the Illinois modification: e(c) is smooth and
    // decreasing, so a handful of integrations reach |e(c) − e| < 1e-10.
    double lo = 0.0, hi = 1.0;
    double f_lo = 1.0 - e, f_hi = restitution(hi) - e;
    while (f_hi > 0.0) {
        lo = hi;
        f_lo = f_hi;
        hi *= 2.0;
        f_hi = restitution(hi) - e;
    }
    int side = 0;
    for (int iteration = 0; iteration < 100; ++iteration) {
        const double c = (lo * f_hi - hi * f_lo) / (f_hi - f_lo);
        const double f = restitution(c) - e;
        if (std::abs(f) < 1e-10 || hi - lo < 1e-12 * hi) {
            return c;
        }
        if (f > 0.0) {
            lo = c;
            f_lo = f;
            if (side == -1) {
                f_hi *= 0.5;
            }
            side = -1;
        } else {
            hi = c;
            f_hi = f;
            if (side == 1) {
                f_lo *= 0.5;
            }
            side = 1;
        }
    }
    return 0.5 * (lo + hi);
}

} // namespace grains::hertz_damping
