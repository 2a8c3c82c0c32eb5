#pragma once
// The nonsmooth solvers of cd, behind one interface (docs/theory/cd.md): given a frictional
// contact problem
//
//     U = W̃ r + q̃  for every contact,   Signorini–Coulomb between U and r (coulomb_local.hpp),
//
// find the percussions r. A Problem supplies, per contact c:
//     block(c)          W̃_cc, the law-form diagonal block (D × D)
//     block_inverse(c)  W̃_cc⁻¹ (the sticking test of the local solvers)
//     friction(c)       μ_c
//     velocity(c)       U_c for the current percussions
//     apply(c, Δr)      what follows from r_c ← r_c + Δr (body velocities, or nothing)
//     free_velocity(c)  q̃_c = U_c at r = 0
//     gain(c)           1 + e per component: U_c ∘ gain(c) is the symmetric-form velocity
//                       v_c = W r + q̄ (W symmetric positive semidefinite), the form APGD needs
//     reset(contacts)   the state of r = 0 for these contacts' bodies
//     roundoff(c)       the size of the terms whose difference velocity(c) is (0 when U is
//                       formed otherwise): what the round-off of U_c is relative to
// Two problems implement it: BodyProblem (a cd step, matrix-free through the bodies) and
// SparseProblem (an explicit W, from an FCLib file).
//
// Stopping rule, the same for every solver (Siconos 4.4's fc3d_compute_error, so that figures
// compare across codes): the 2-norm over contacts of the natural-map residual
// ε_c = r_c − P_K(r_c − (U_c + μ_c ‖U_T,c‖ e_N)), divided by s = max(‖q̃‖, ‖r‖, ‖U‖) (norms over
// all contacts of the sub-problem) when s > DBL_EPSILON, and taken as it is otherwise, checked
// every `residual_interval` iterations and at the end.
//
// One addition, for the matrix-free problem of a cd step: its U_c is a difference of body
// velocities, so it carries an absolute round-off of a few ε_mach times the size ū_c of the
// terms (roundoff(c)), whatever the percussions. Where ū ≫ s — grains that touch at (nearly)
// zero relative velocity with no load while they move, a Newton's cradle after its impact —
// τ s is below that round-off and no solver can meet it. Such a sub-problem also stops when
// ‖ε‖ ≤ 16 ε_mach ‖ū‖, the accuracy to which U is known (`Residual::met`); its reported residual
// is still the normalised one. An explicit W (an FCLib file) has roundoff(c) = 0: there the
// round-off of W r + q is of order ε_mach s, which the relative rule covers.
//
// Both solvers take an optional monitor, called as monitor(iteration, residual) at every check:
// the residual history of one uninterrupted solve (grains solve --history), at no cost when it
// is the default no-op.
#include "solvers/cd/coulomb_local.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <span>
#include <string>

namespace grains::cd {

enum class SolverKind { nsgs, apgd };
enum class SweepOrder { forward, backward, alternate };

struct SolverSettings {
    SolverKind kind = SolverKind::nsgs;
    double tolerance = 1e-10;       // on the normalised natural-map residual
    int max_iterations = 10000;     // sweeps (nsgs) or iterations (apgd)
    int residual_interval = 1;      // iterations between two residual checks
    double over_relaxation = 1.0;   // nsgs: r_c ← ω r_c^local + (1 − ω) r_c, ω in (0, 2)
    bool coulomb_correction = true; // apgd: fixed point on the de Saxcé term (apgd.hpp)
    SweepOrder order = SweepOrder::forward;
    LocalSettings local; // the one-contact solver of nsgs
};

struct SolverStats {
    int iterations = 0;    // sweeps (nsgs) or iterations (apgd)
    double residual = 0.0; // normalised natural-map residual at the end
    bool converged = false;
    std::uint64_t contact_updates = 0; // local solves (nsgs) or contacts × products (apgd)
};

// The default monitor of nsgs and apgd: records nothing.
struct NoMonitor {
    void operator()(int, double) const {}
};

// The residual of a sub-problem from its sums over contacts: ‖ε‖², ‖q̃‖², ‖r‖², ‖U‖², ‖ū‖².
struct Residual {
    double normalised = 0.0; // Siconos' value, the one reported
    double absolute = 0.0;   // ‖ε‖
    double floor = 0.0;      // 16 ε_mach ‖ū‖, the round-off of U

    Residual() = default;
    Residual(double e2, double q2, double r2, double u2, double roundoff2)
        : absolute(std::sqrt(e2)),
          floor(16.0 * std::numeric_limits<double>::epsilon() * std::sqrt(roundoff2)) {
        const double scale = std::sqrt(std::max({q2, r2, u2}));
        normalised = scale > std::numeric_limits<double>::epsilon() ? absolute / scale : absolute;
    }
    bool met(double tolerance) const { return normalised <= tolerance || absolute <= floor; }
};

// The residual of the contacts listed, at the current state.
template <int D, class Problem>
Residual residual(const Problem& p, std::span<const std::uint32_t> contacts,
                  std::span<const Vec<D>> r) {
    double e2 = 0.0, q2 = 0.0, r2 = 0.0, u2 = 0.0, f2 = 0.0;
    for (const std::uint32_t c : contacts) {
        const Vec<D> u = p.velocity(c);
        e2 += natural_map_residual2<D>(r[c], u, p.friction(c));
        q2 += p.free_velocity(c).squaredNorm();
        r2 += r[c].squaredNorm();
        u2 += u.squaredNorm();
        const double f = p.roundoff(c);
        f2 += f * f;
    }
    return {e2, q2, r2, u2, f2};
}

// Nonsmooth Gauss–Seidel: contact after contact, the one-contact problem with the others'
// percussions frozen is solved exactly (2D) or to the local tolerance (3D), and its change is
// applied at once, so the next contact sees it. The contacts are swept in the order given — the
// contact network's key order: grain after grain, a grain's grain partners before its walls —
// which follows the grains' numbering and is the same whatever the threads.
template <int D, class Problem, class Monitor = NoMonitor>
SolverStats nsgs(Problem& p, std::span<const std::uint32_t> contacts, std::span<Vec<D>> r,
                 const SolverSettings& settings, Monitor&& monitor = {}) {
    SolverStats stats;
    const double omega = settings.over_relaxation;
    // The state (body velocities) of the warm start r.
    p.reset(contacts);
    for (const std::uint32_t c : contacts) {
        p.apply(c, r[c]);
    }
    if (contacts.empty()) {
        stats.converged = true;
        return stats;
    }
    auto update = [&](std::uint32_t c) {
        const Block<D>& W = p.block(c);
        const Vec<D> q = p.velocity(c) - W * r[c];
        Vec<D> local = r[c];
        solve_local(W, q, p.friction(c), local, settings.local, &p.block_inverse(c));
        if (omega != 1.0) {
            local = omega * local + (1.0 - omega) * r[c];
        }
        const Vec<D> dr = local - r[c];
        r[c] = local;
        p.apply(c, dr);
    };
    for (int sweep = 1; sweep <= settings.max_iterations; ++sweep) {
        if (settings.order == SweepOrder::forward ||
            (sweep % 2 == 1 && settings.order == SweepOrder::alternate)) {
            for (const std::uint32_t c : contacts) {
                update(c);
            }
        } else {
            for (auto it = contacts.rbegin(); it != contacts.rend(); ++it) {
                update(*it);
            }
        }
        stats.iterations = sweep;
        stats.contact_updates += contacts.size();
        if (sweep % settings.residual_interval == 0 || sweep == settings.max_iterations) {
            const Residual e = residual<D>(p, contacts, r);
            stats.residual = e.normalised;
            monitor(sweep, stats.residual);
            if (e.met(settings.tolerance)) {
                stats.converged = true;
                break;
            }
        }
    }
    return stats;
}

} // namespace grains::cd
