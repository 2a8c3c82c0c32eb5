#pragma once
// Accelerated projected gradient (APGD) on the cone complementarity relaxation of the frictional
// contact problem (Mazhar, Heyn, Negrut, Tasora, ACM Trans. Graph. 34(3) 2015, "Using Nesterov's
// method to accelerate multibody dynamics with friction and contact", Algorithm 2; Nesterov 1983):
//
//     min ½ rᵀ W r + q̄ᵀ r   over r ∈ K = Π_c K_μc,
//
// with W symmetric positive semidefinite (the symmetric form v = W r + q̄ of the problem, see
// solver.hpp: v = U ∘ (1 + e)). Its optimality conditions are the Coulomb law with û replaced by
// v (Anitescu's relaxation: no μ‖v_T‖ term), so its solutions separate a little when they slide;
// what counts, as for nsgs, is the Coulomb natural-map residual of the true law (solver.hpp).
// With `coulomb_correction` (the default), the de Saxcé term μ‖v_T‖ e_N at y is added to the
// gradient and frozen for the iteration: the projected step then is the natural-map fixed point
// of the Coulomb law itself (de Saxcé & Feng 1998; the successive convex approximations of
// Acary, Cadoux, Lemaréchal & Malick 2011 with one inner iteration), accelerated. It has no
// convergence proof: it solves some FCLib problems to 10⁻⁸ and stalls on others between 10⁻⁶
// and 4·10⁻³ (docs/performance.md); without it apgd is the plain CCP relaxation.
//
// Iteration (matrix-free: a product W r is a pass over the contacts through the problem):
//     g = W y + q̄;  r⁺ = P_K(y − g/L);  while f(r⁺) > f(y) + g·(r⁺ − y) + L/2‖r⁺ − y‖²: L ← 2L
//     θ⁺ = (−θ² + θ√(θ² + 4))/2,  β = θ(1 − θ)/(θ² + θ⁺),  y = r⁺ + β (r⁺ − r)
//     restart (y = r⁺, θ⁺ = 1) when g·(r⁺ − r) > 0 (O'Donoghue & Candès 2015);  L ← 0.9 L
// L starts from a local Lipschitz estimate ‖W(r₀ − r₁)‖/‖r₀ − r₁‖. The iterate with the smallest
// Coulomb residual is returned.
#include "solvers/cd/solver.hpp"

#include <algorithm>
#include <limits>
#include <vector>

namespace grains::cd {

template <int D>
struct ApgdWorkspace {
    std::vector<Vec<D>> y, g, previous, trial, v, best;
};

namespace detail {

// v = W x + q̄ for the listed contacts (symmetric form), x given per list position.
template <int D, class Problem>
void symmetric_product(Problem& p, std::span<const std::uint32_t> contacts,
                       const std::vector<Vec<D>>& x, std::vector<Vec<D>>& v) {
    p.reset(contacts);
    for (std::size_t k = 0; k < contacts.size(); ++k) {
        p.apply(contacts[k], x[k]);
    }
    for (std::size_t k = 0; k < contacts.size(); ++k) {
        v[k] = p.velocity(contacts[k]).cwiseProduct(p.gain(contacts[k]));
    }
}

// The normalised Coulomb residual of x, with v = W x + q̄ its symmetric-form velocity.
template <int D, class Problem>
double residual_of(const Problem& p, std::span<const std::uint32_t> contacts,
                   const std::vector<Vec<D>>& x, const std::vector<Vec<D>>& v) {
    double e2 = 0.0, q2 = 0.0, r2 = 0.0, u2 = 0.0;
    for (std::size_t k = 0; k < contacts.size(); ++k) {
        const std::uint32_t c = contacts[k];
        const Vec<D> u = v[k].cwiseQuotient(p.gain(c));
        e2 += natural_map_residual2<D>(x[k], u, p.friction(c));
        q2 += p.free_velocity(c).squaredNorm();
        r2 += x[k].squaredNorm();
        u2 += u.squaredNorm();
    }
    const double scale = std::sqrt(std::max({q2, r2, u2}));
    return scale > 0.0 ? std::sqrt(e2) / scale : 0.0;
}

template <int D, class Problem>
double objective(const Problem& p, std::span<const std::uint32_t> contacts,
                 const std::vector<Vec<D>>& x, const std::vector<Vec<D>>& v) {
    // f = ½ xᵀ W x + q̄ᵀ x = ½ x · (v + q̄) with v = W x + q̄.
    double f = 0.0;
    for (std::size_t k = 0; k < contacts.size(); ++k) {
        const std::uint32_t c = contacts[k];
        const Vec<D> q_bar = p.free_velocity(c).cwiseProduct(p.gain(c));
        f += 0.5 * x[k].dot(v[k] + q_bar);
    }
    return f;
}

} // namespace detail

template <int D, class Problem, class Monitor = NoMonitor>
SolverStats apgd(Problem& p, std::span<const std::uint32_t> contacts, std::span<Vec<D>> r,
                 const SolverSettings& settings, ApgdWorkspace<D>& w, Monitor&& monitor = {}) {
    SolverStats stats;
    const std::size_t m = contacts.size();
    if (m == 0) {
        stats.converged = true;
        return stats;
    }
    for (auto* a : {&w.y, &w.g, &w.previous, &w.trial, &w.v, &w.best}) {
        a->resize(m);
    }
    auto project = [&](std::vector<Vec<D>>& x) {
        for (std::size_t k = 0; k < m; ++k) {
            x[k] = project_on_cone<D>(x[k], p.friction(contacts[k]));
        }
    };
    auto store = [&](const std::vector<Vec<D>>& x) {
        p.reset(contacts);
        for (std::size_t k = 0; k < m; ++k) {
            r[contacts[k]] = x[k];
            p.apply(contacts[k], x[k]);
        }
    };
    for (std::size_t k = 0; k < m; ++k) {
        w.previous[k] = project_on_cone<D>(r[contacts[k]], p.friction(contacts[k]));
    }
    // Lipschitz estimate from two nearby points.
    w.y = w.previous;
    for (std::size_t k = 0; k < m; ++k) {
        w.trial[k] = w.previous[k] + Vec<D>::Constant(1e-3 * (1.0 + w.previous[k].norm()));
    }
    detail::symmetric_product<D>(p, contacts, w.previous, w.g);
    detail::symmetric_product<D>(p, contacts, w.trial, w.v);
    double num = 0.0, den = 0.0;
    for (std::size_t k = 0; k < m; ++k) {
        num += (w.v[k] - w.g[k]).squaredNorm();
        den += (w.trial[k] - w.previous[k]).squaredNorm();
    }
    double L = std::max(std::sqrt(num / den), 1e-300);
    double theta = 1.0;
    double best = std::numeric_limits<double>::infinity();
    w.best = w.previous;
    for (int it = 1; it <= settings.max_iterations; ++it) {
        detail::symmetric_product<D>(p, contacts, w.y, w.g); // gradient at y
        const double f_y = detail::objective<D>(p, contacts, w.y, w.g);
        // The de Saxcé term μ‖v_T‖ e_N at y, frozen for this iteration: the step then aims at
        // the Coulomb law itself rather than at its convex relaxation.
        if (settings.coulomb_correction) {
            for (std::size_t k = 0; k < m; ++k) {
                const double s = p.friction(contacts[k]) * w.g[k].template tail<D - 1>().norm();
                w.g[k][0] += s;
            }
        }
        double f_trial = 0.0;
        for (int backtrack = 0; backtrack < 60; ++backtrack) {
            for (std::size_t k = 0; k < m; ++k) {
                w.trial[k] = w.y[k] - w.g[k] / L;
            }
            project(w.trial);
            detail::symmetric_product<D>(p, contacts, w.trial, w.v);
            f_trial = detail::objective<D>(p, contacts, w.trial, w.v);
            double bound = f_y;
            for (std::size_t k = 0; k < m; ++k) {
                const Vec<D> d = w.trial[k] - w.y[k];
                bound += w.g[k].dot(d) + 0.5 * L * d.squaredNorm();
            }
            if (f_trial <= bound + 1e-15 * std::abs(bound)) {
                break;
            }
            L *= 2.0;
        }
        stats.contact_updates += 2 * m;
        const double theta_next = 0.5 * (-theta * theta + theta * std::sqrt(theta * theta + 4.0));
        const double beta = theta * (1.0 - theta) / (theta * theta + theta_next);
        double restart = 0.0;
        for (std::size_t k = 0; k < m; ++k) {
            restart += w.g[k].dot(w.trial[k] - w.previous[k]);
        }
        for (std::size_t k = 0; k < m; ++k) {
            w.y[k] = w.trial[k] + beta * (w.trial[k] - w.previous[k]);
        }
        theta = theta_next;
        if (restart > 0.0) {
            w.y = w.trial;
            theta = 1.0;
        }
        w.previous = w.trial;
        L *= 0.9;
        stats.iterations = it;
        if (it % settings.residual_interval == 0 || it == settings.max_iterations) {
            const double e = detail::residual_of<D>(p, contacts, w.trial, w.v);
            monitor(it, e);
            if (e < best) {
                best = e;
                w.best = w.trial;
            }
            if (e <= settings.tolerance) {
                break;
            }
        }
    }
    store(w.best);
    stats.residual = best;
    stats.converged = best <= settings.tolerance;
    return stats;
}

} // namespace grains::cd
