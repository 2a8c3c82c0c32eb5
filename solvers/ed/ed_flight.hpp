#pragma once
// Exact free flight and the times of ed's events (docs/theory/ed.md, "Flight and event times").
//
// Between events a grain moves on a parabola and keeps its spin:
//     x(t + τ) = x + v τ + a τ²/2,   v(t + τ) = v + a τ,   a = g (free grain) or 0 (fixed grain).
// Every event is the first instant at which a clearance f(τ), a polynomial of degree ≤ 4, has
// become ≤ 0 while decreasing:
//     grain–grain   f = |ℓ(τ)|² − σ²,  ℓ(τ) = ℓ₀ + u τ + Δa τ²/2,  σ = r_i + r_j
//                   (Δa = a_j − a_i = 0 for two free grains: linear relative motion, degree 2;
//                   a free grain and a fixed one under gravity: degree 4)
//     grain–wall    f = (x(τ) − p(τ))·n − r,  p(τ) = p + v_w τ                     (degree 2)
//     cell face     f = (hi − x_a(τ)) upwards, (x_a(τ) − lo) downwards             (degree 2)
//     list shell    f = δ² − |x(τ) − x_n|²                                  (degree 2, or 4)
// The rule, "the first τ ≥ 0 with f(τ) ≤ 0 and f decreasing", is what keeps event detection
// robust to round-off:
//   - a pair that has just collided is receding (f' > 0), so the collision just processed is not
//     found again even when round-off left f(0) a hair below 0 (the approaching test u·ℓ < 0);
//   - a pair that round-off left slightly overlapping while approaching collides at once (τ = 0)
//     instead of being missed; how much overlap is round-off is checked where the collision is
//     processed (EdModel::overlap_tolerance);
//   - a face is crossed in the direction of motion only (f decreasing), so a grain that round-off
//     left on the wrong side of the face it has just crossed is not sent back.
//
// Roots are taken in the forms that do not cancel (the "citardauq" form c / (−b + √Δ) of the
// smaller root when b < 0). Degree 4 has no such closed form worth its round-off: the roots of f'
// (degree 3), found the same way from those of f'' (degree 2), split [0, T] into pieces where f
// is monotone, and the first decreasing piece that reaches 0 is bracketed and refined by
// safeguarded Newton steps (bisection when Newton leaves the bracket) to a bracket of a few ulp.
// The earlier end of the bracket is returned: a collision or a shell exit is never reported late.
#include "core/space.hpp"

#include <array>
#include <cmath>
#include <limits>

namespace grains::ed {

inline constexpr double never = std::numeric_limits<double>::infinity();

// First τ ≥ 0 at which h(τ) = h0 + w τ + α τ²/2 is ≤ 0 and decreasing; `never` if there is none.
inline double first_entry_quadratic(double h0, double w, double alpha) {
    if (alpha == 0.0) {
        if (!(w < 0.0)) {
            return never;
        }
        return h0 <= 0.0 ? 0.0 : h0 / -w;
    }
    if (alpha > 0.0) {
        // Decreasing on [0, −w/α) only, if w < 0: the smaller root, in citardauq form.
        if (!(w < 0.0)) {
            return never;
        }
        if (h0 <= 0.0) {
            return 0.0;
        }
        const double disc = w * w - 2.0 * alpha * h0;
        if (disc < 0.0) {
            return never;
        }
        return 2.0 * h0 / (-w + std::sqrt(disc));
    }
    // α < 0: decreasing from τc = max(0, −w/α) on, for ever.
    if (w > 0.0) {
        const double tc = w / -alpha;
        const double hc = h0 + 0.5 * w * tc; // h at its maximum
        if (hc <= 0.0) {
            return tc; // never emerged above 0: it re-enters at the top of its flight
        }
        const double disc = w * w - 2.0 * alpha * h0;
        return (-w - std::sqrt(disc)) / alpha; // both terms of one sign: no cancellation
    }
    if (h0 <= 0.0) {
        return 0.0;
    }
    const double disc = w * w - 2.0 * alpha * h0;
    return 2.0 * h0 / (-w + std::sqrt(disc));
}

// Earliest grain–grain contact for linear relative motion, ℓ(τ) = ℓ₀ + u τ:
// f = u² τ² + 2 b τ + c, b = ℓ₀·u, c = ℓ₀² − σ². Returns a τ < tmax, or `never` when there is
// none before tmax; the test c > −2 b tmax discards, without a square root, contacts that cannot
// come before tmax (the root is at least c/(−2b)). Most pairs of a prediction fail one of the
// two first tests (half of them recede), unpredictably: both are evaluated and joined without a
// branch, leaving one branch that is mostly not taken (a mispredicted branch costs more than the
// few products saved).
template <int D>
inline double first_contact_linear(const Vec<D>& l0, const Vec<D>& u, double sigma, double tmax) {
    const double b = l0.dot(u);
    const double c = l0.squaredNorm() - sigma * sigma;
    // Receding (or at rest with respect to each other), or beyond tmax; b < 0 and c ≤ 0 (an
    // overlap while approaching) passes.
    if (!(static_cast<int>(b < 0.0) & static_cast<int>(c <= -2.0 * b * tmax))) {
        return never;
    }
    if (c <= 0.0) {
        return 0.0;
    }
    const double u2 = u.squaredNorm();
    const double disc = b * b - u2 * c;
    if (disc < 0.0) {
        return never;
    }
    return c / (-b + std::sqrt(disc));
}

// A polynomial of degree ≤ 4: f(τ) = Σ c_k τ^k.
struct Quartic {
    std::array<double, 5> c{};

    double operator()(double t) const {
        return (((c[4] * t + c[3]) * t + c[2]) * t + c[1]) * t + c[0];
    }
    double slope(double t) const {
        return ((4.0 * c[4] * t + 3.0 * c[3]) * t + 2.0 * c[2]) * t + c[1];
    }
};

namespace detail {

// Refines the root of a function f monotone on [lo, hi] whose sign differs at the two ends;
// returns the end of the final bracket on the side of `lo` (a bracket of a few ulp, or the
// bracket after 200 steps).
template <class F, class Fp>
double refine_root(const F& f, const Fp& fp, double lo, double hi) {
    const bool positive_at_lo = f(lo) > 0.0;
    double t = 0.5 * (lo + hi);
    for (int k = 0; k < 200 && hi - lo > 4.0 * std::numeric_limits<double>::epsilon() * hi; ++k) {
        const double ft = f(t);
        if ((ft > 0.0) == positive_at_lo) {
            lo = t;
        } else {
            hi = t;
        }
        const double s = fp(t);
        double next = s != 0.0 ? t - ft / s : lo;
        if (!(next > lo && next < hi)) {
            next = 0.5 * (lo + hi);
        }
        t = next;
    }
    return lo;
}

// Sign-changing roots of the cubic p(τ) = Σ_{k≤3} d_k τ^k in (0, T), ascending; returns their
// count. Pieces between the roots of p' (a quadratic) are monotone.
inline int cubic_roots(const std::array<double, 4>& d, double T, std::array<double, 3>& out) {
    auto p = [&](double t) { return ((d[3] * t + d[2]) * t + d[1]) * t + d[0]; };
    auto dp = [&](double t) { return (3.0 * d[3] * t + 2.0 * d[2]) * t + d[1]; };
    // Breakpoints: 0, the roots of p' = 3 d3 τ² + 2 d2 τ + d1 in (0, T), T.
    std::array<double, 4> edge{0.0, T, T, T};
    int edges = 1;
    const double A = 3.0 * d[3], B = 2.0 * d[2], C = d[1];
    if (A != 0.0) {
        const double disc = B * B - 4.0 * A * C;
        if (disc > 0.0) {
            const double q = -0.5 * (B + std::copysign(std::sqrt(disc), B));
            double r1 = q / A, r2 = q != 0.0 ? C / q : r1;
            if (r1 > r2) {
                std::swap(r1, r2);
            }
            for (double r : {r1, r2}) {
                if (r > 0.0 && r < T) {
                    edge[edges++] = r;
                }
            }
        }
    } else if (B != 0.0) {
        const double r = -C / B;
        if (r > 0.0 && r < T) {
            edge[edges++] = r;
        }
    }
    edge[edges++] = T;
    int count = 0;
    for (int k = 0; k + 1 < edges; ++k) {
        const double a = edge[k], b = edge[k + 1];
        const double pa = p(a), pb = p(b);
        if ((pa > 0.0 && pb <= 0.0) || (pa < 0.0 && pb >= 0.0)) {
            out[count++] = refine_root(p, dp, a, b);
        }
    }
    return count;
}

} // namespace detail

// First τ in [0, T] at which f(τ) ≤ 0 and f is decreasing (the rule above); `never` if none.
inline double first_entry(const Quartic& f, double T) {
    if (!(T > 0.0)) {
        return never;
    }
    // Pieces of monotony of f: between 0, the roots of f' in (0, T), and T.
    const std::array<double, 4> d{f.c[1], 2.0 * f.c[2], 3.0 * f.c[3], 4.0 * f.c[4]};
    std::array<double, 3> critical{};
    const int m = detail::cubic_roots(d, T, critical);
    std::array<double, 5> edge{};
    int edges = 0;
    edge[edges++] = 0.0;
    for (int k = 0; k < m; ++k) {
        edge[edges++] = critical[k];
    }
    edge[edges++] = T;
    auto fp = [&](double t) { return f.slope(t); };
    for (int k = 0; k + 1 < edges; ++k) {
        const double a = edge[k], b = edge[k + 1];
        // The piece is decreasing if f' < 0 inside it (f' keeps one sign on the piece).
        if (!(f.slope(0.5 * (a + b)) < 0.0)) {
            continue;
        }
        const double fa = f(a);
        if (fa <= 0.0) {
            return a;
        }
        if (f(b) <= 0.0) {
            return detail::refine_root(f, fp, a, b);
        }
    }
    return never;
}

// Clearance f(τ) = |ℓ₀ + u τ + Δa τ²/2|² − σ² of two grains, as a polynomial.
template <int D>
inline Quartic contact_clearance(const Vec<D>& l0, const Vec<D>& u, const Vec<D>& da,
                                 double sigma) {
    Quartic f;
    f.c[0] = l0.squaredNorm() - sigma * sigma;
    f.c[1] = 2.0 * l0.dot(u);
    f.c[2] = u.squaredNorm() + l0.dot(da);
    f.c[3] = u.dot(da);
    f.c[4] = 0.25 * da.squaredNorm();
    return f;
}

// Upper bound of the time at which |Δ + v τ + a τ²/2| can stay below R: from
// |Δ(τ)| ≥ |a| τ²/2 − |v| τ − |Δ|, the positive root of |a| τ²/2 − |v| τ − (|Δ| + R) = 0; for
// a = 0, (|Δ| + R)/|v|. Used to bound the search of degree-4 roots.
template <int D>
inline double escape_bound(const Vec<D>& delta, const Vec<D>& v, const Vec<D>& a, double R) {
    const double an = a.norm(), vn = v.norm(), c = delta.norm() + R;
    if (an == 0.0) {
        return vn > 0.0 ? c / vn : never;
    }
    return (vn + std::sqrt(vn * vn + 2.0 * an * c)) / an;
}

// First time the point x(τ) = Δ + v τ + a τ²/2 (Δ its offset from the centre) leaves the ball
// of radius R around the centre: f = R² − |x(τ)|², which starts ≥ 0.
template <int D>
inline double shell_exit(const Vec<D>& delta, const Vec<D>& v, const Vec<D>& a, double R) {
    if (a.squaredNorm() == 0.0) {
        // R² − Δ² − 2 b τ − v² τ² = 0, b = Δ·v: the positive root, without cancellation.
        const double v2 = v.squaredNorm();
        if (v2 == 0.0) {
            return never;
        }
        const double b = delta.dot(v);
        const double c = R * R - delta.squaredNorm();
        if (c < 0.0 || (c == 0.0 && b >= 0.0)) {
            return 0.0; // outside already, or on the sphere and not heading in
        }
        const double root = std::sqrt(b * b + v2 * c);
        return b >= 0.0 ? c / (b + root) : (root - b) / v2;
    }
    Quartic f = contact_clearance<D>(delta, v, a, R);
    for (double& c : f.c) {
        c = -c;
    }
    return first_entry(f, escape_bound<D>(delta, v, a, R) * (1.0 + 1e-12));
}

} // namespace grains::ed
