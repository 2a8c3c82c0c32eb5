#pragma once
// Accelerated projected gradient (APGD) for the frictional contact problem, on its cone
// complementarity form (Mazhar, Heyn, Negrut & Tasora, ACM Trans. Graph. 34(3) 2015, Algorithm 2;
// Nesterov 1983), inside a fixed point on the de Saxcé term (de Saxcé & Feng 1998; Acary,
// Cadoux, Lemaréchal & Malick, CMAME 200 (2011)). docs/theory/cd.md derives and discusses it.
//
// Symmetric form (solver.hpp): v = W r + q̄, W symmetric positive semidefinite, v = U ∘ (1 + e).
// Coulomb's law in de Saxcé's form is K ∋ r ⊥ v + σ(v) e_N ∈ K*, σ_c(v) = μ_c ‖v_T,c‖: for a
// frozen σ it is the optimality condition of the convex problem
//
//     QP(σ):  min f_σ(r) = ½ rᵀ W r + (q̄ + σ e_N)ᵀ r   over r ∈ K = Π_c K_μc,
//
// and Coulomb's law is the fixed point σ = σ(v(r*(σ))). APGD minimises QP(σ) (matrix-free: a
// product W r is one pass over the contacts through the problem):
//
//     g = v_y + σ e_N;  r⁺ = P_K(y − g/L);  while (r⁺ − y)·W(r⁺ − y) > L ‖r⁺ − y‖²: L ← 2L
//     θ⁺ = (−θ² + θ√(θ² + 4))/2,  β = θ(1 − θ)/(θ² + θ⁺),  y = r⁺ + β (r⁺ − r)
//     restart (y = r⁺, θ⁺ = 1) when (y − r⁺)·(r⁺ − r) > 0 (O'Donoghue & Candès 2015);  L ← 0.9 L
//
// The step test is the sufficient decrease f_σ(r⁺) ≤ f_σ(y) + g·(r⁺ − y) + L/2 ‖r⁺ − y‖² written
// for a quadratic: f_σ(y + d) − f_σ(y) − g·d = ½ dᵀ W d exactly, and W d = v(r⁺) − v(y). In this
// form σ drops out, and it is free of the cancellation of comparing two values of f that agree
// to 16 digits near the solution. Velocities are linear in r, so v_y = v⁺ + β (v⁺ − v): one
// product per iteration, plus one per doubling of L.
//
// σ is frozen during the iterations and refreshed from the current iterate r⁺ when the natural
// map of QP(σ), ε_σ = r⁺ − P_K(r⁺ − (v⁺ + σ e_N)), is no larger than the change the refresh
// would make, ‖σ(v⁺) − σ‖ (an inexact fixed point: solving QP(σ) further would not bring the
// Coulomb residual down, since ‖ε_Coulomb‖ ≤ ‖ε_σ‖ + ‖σ(v⁺) − σ‖ ≤ 2 ‖σ(v⁺) − σ‖ there, P_K being
// non-expansive). The momentum is kept across a refresh: σ changes by a small amount when it is
// refreshed, and restarting the acceleration at each refresh slows the settled piles of
// validation/cd down by more than 3× (docs/theory/cd.md). Without `coulomb_correction`, σ = 0
// throughout: plain APGD on the convex relaxation (Anitescu's), whose solutions separate a
// little where they slide.
//
// Stops when the Coulomb natural-map residual of r⁺ (the true law, solver.hpp's rule) meets the
// tolerance, checked every `residual_interval` iterations; the iterate with the smallest one is
// returned. L starts from a local estimate ‖W(r₁ − r₀)‖/‖r₁ − r₀‖.
#include "solvers/cd/solver.hpp"

#include <algorithm>
#include <limits>
#include <vector>

namespace grains::cd {

template <int D>
struct ApgdWorkspace {
    std::vector<Vec<D>> y, v_y, previous, v_previous, trial, v_trial, best;
    std::vector<double> sigma;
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

// The Coulomb residual of an iterate x with v = W x + q̄ (solver.hpp's rule). The bodies must be
// in the state of v (roundoff).
template <int D, class Problem>
Residual coulomb_residual(const Problem& p, std::span<const std::uint32_t> contacts,
                          const std::vector<Vec<D>>& x, const std::vector<Vec<D>>& v) {
    double e2 = 0.0, q2 = 0.0, r2 = 0.0, u2 = 0.0, f2 = 0.0;
    for (std::size_t k = 0; k < contacts.size(); ++k) {
        const std::uint32_t c = contacts[k];
        const Vec<D> u = v[k].cwiseQuotient(p.gain(c));
        e2 += natural_map_residual2<D>(x[k], u, p.friction(c));
        q2 += p.free_velocity(c).squaredNorm();
        r2 += x[k].squaredNorm();
        u2 += u.squaredNorm();
        const double f = p.roundoff(c);
        f2 += f * f;
    }
    return {e2, q2, r2, u2, f2};
}

// Whether σ is due for a refresh at x: ‖ε_σ‖ (the natural map of QP(σ)) ≤ ‖σ(v) − σ‖.
template <int D, class Problem>
bool refresh_due(const Problem& p, std::span<const std::uint32_t> contacts,
                 const std::vector<Vec<D>>& x, const std::vector<Vec<D>>& v,
                 const std::vector<double>& sigma) {
    double inner2 = 0.0, drift2 = 0.0;
    for (std::size_t k = 0; k < contacts.size(); ++k) {
        const double mu = p.friction(contacts[k]);
        Vec<D> g = v[k];
        g[0] += sigma[k];
        inner2 += (x[k] - project_on_cone<D>(Vec<D>(x[k] - g), mu)).squaredNorm();
        const double s = mu * v[k].template tail<D - 1>().norm() - sigma[k];
        drift2 += s * s;
    }
    return inner2 <= drift2;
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
    for (auto* a : {&w.y, &w.v_y, &w.previous, &w.v_previous, &w.trial, &w.v_trial, &w.best}) {
        a->resize(m);
    }
    w.sigma.resize(m);
    const bool correction = settings.coulomb_correction;
    auto refresh_sigma = [&](const std::vector<Vec<D>>& v) {
        for (std::size_t k = 0; k < m; ++k) {
            w.sigma[k] =
                correction ? p.friction(contacts[k]) * v[k].template tail<D - 1>().norm() : 0.0;
        }
    };
    for (std::size_t k = 0; k < m; ++k) {
        w.previous[k] = project_on_cone<D>(r[contacts[k]], p.friction(contacts[k]));
    }
    // Lipschitz estimate from two nearby points.
    for (std::size_t k = 0; k < m; ++k) {
        w.trial[k] = w.previous[k] + Vec<D>::Constant(1e-3 * (1.0 + w.previous[k].norm()));
    }
    detail::symmetric_product<D>(p, contacts, w.previous, w.v_previous);
    detail::symmetric_product<D>(p, contacts, w.trial, w.v_trial);
    stats.contact_updates += 2 * m;
    double num = 0.0, den = 0.0;
    for (std::size_t k = 0; k < m; ++k) {
        num += (w.v_trial[k] - w.v_previous[k]).squaredNorm();
        den += (w.trial[k] - w.previous[k]).squaredNorm();
    }
    double L = std::max(std::sqrt(num / den), 1e-300);
    refresh_sigma(w.v_previous);
    w.y = w.previous;
    w.v_y = w.v_previous;
    w.best = w.previous;
    // The bodies are in the state of the last product, that of the iterate measured (roundoff).
    Residual best = detail::coulomb_residual<D>(p, contacts, w.previous, w.v_previous);
    double theta = 1.0;
    for (int it = 1; it <= settings.max_iterations && !best.met(settings.tolerance); ++it) {
        for (int backtrack = 0; backtrack < 60; ++backtrack) {
            for (std::size_t k = 0; k < m; ++k) {
                Vec<D> g = w.v_y[k];
                g[0] += w.sigma[k];
                w.trial[k] = project_on_cone<D>(Vec<D>(w.y[k] - g / L), p.friction(contacts[k]));
            }
            detail::symmetric_product<D>(p, contacts, w.trial, w.v_trial);
            stats.contact_updates += m;
            double curvature = 0.0, step2 = 0.0; // dᵀ W d and ‖d‖², d = r⁺ − y
            for (std::size_t k = 0; k < m; ++k) {
                const Vec<D> d = w.trial[k] - w.y[k];
                curvature += d.dot(w.v_trial[k] - w.v_y[k]);
                step2 += d.squaredNorm();
            }
            if (curvature <= L * step2) {
                break;
            }
            L *= 2.0;
        }
        const double theta_next = 0.5 * (-theta * theta + theta * std::sqrt(theta * theta + 4.0));
        const double beta = theta * (1.0 - theta) / (theta * theta + theta_next);
        double restart = 0.0;
        for (std::size_t k = 0; k < m; ++k) {
            restart += (w.y[k] - w.trial[k]).dot(w.trial[k] - w.previous[k]);
        }
        if (restart > 0.0) {
            w.y = w.trial;
            w.v_y = w.v_trial;
            theta = 1.0;
        } else {
            for (std::size_t k = 0; k < m; ++k) {
                w.y[k] = w.trial[k] + beta * (w.trial[k] - w.previous[k]);
                w.v_y[k] = w.v_trial[k] + beta * (w.v_trial[k] - w.v_previous[k]);
            }
            theta = theta_next;
        }
        std::swap(w.previous, w.trial);
        std::swap(w.v_previous, w.v_trial);
        L *= 0.9;
        stats.iterations = it;
        // σ's refresh is tested at every iteration, whatever the residual interval: it is part
        // of the iteration, not of the stopping test.
        if (correction && detail::refresh_due<D>(p, contacts, w.previous, w.v_previous, w.sigma)) {
            refresh_sigma(w.v_previous);
        }
        if (it % settings.residual_interval == 0 || it == settings.max_iterations) {
            const Residual e = detail::coulomb_residual<D>(p, contacts, w.previous, w.v_previous);
            monitor(it, e.normalised);
            if (e.normalised < best.normalised || e.met(settings.tolerance)) {
                best = e;
                w.best = w.previous;
            }
        }
    }
    p.reset(contacts);
    for (std::size_t k = 0; k < m; ++k) {
        r[contacts[k]] = w.best[k];
        p.apply(contacts[k], w.best[k]);
    }
    stats.residual = best.normalised;
    stats.converged = best.met(settings.tolerance);
    return stats;
}

} // namespace grains::cd
