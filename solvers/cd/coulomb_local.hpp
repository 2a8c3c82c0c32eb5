#pragma once
// One contact of a frictional contact problem (docs/theory/cd.md): given the local Delassus
// block W (D × D), the local free velocity q and the friction coefficient μ, find the percussion
// r (normal component first, then the tangential ones) such that, with u = W r + q,
//
//     r ∈ K_μ = {‖r_T‖ ≤ μ r_N},   û = u + μ ‖u_T‖ e_N ∈ K_μ*,   û · r = 0
//
// (Signorini–Coulomb in de Saxcé's form: separation r = 0, u_N ≥ 0; sticking u = 0; sliding
// u_N = 0, r_T = −μ r_N u_T/‖u_T‖).
//
// The residual of a candidate r is the natural map of the same law (the rule Siconos uses since
// 2020, so that figures compare across codes):   ε = r − P_K(r − û),   ‖ε‖.
//
// Solvers:
//   2D  exact: the three cases (separation, sticking, sliding to one side or the other) are
//       closed-form; the one that satisfies its inequalities is the solution.
//   3D  separation and sticking are tried first in closed form (r = 0 when q_N ≥ 0; r = −W⁻¹q
//       when it lies in the cone); otherwise the Alart–Curnier equations (Alart & Curnier 1991,
//       CMAME 92; the form of Siconos' fc3d_AlartCurnier) are solved by a generalised Newton
//       method with an Armijo line search on ½‖F‖², from the given r. If Newton has not met the
//       tolerance after `max_iterations`, a projected fixed point r ← P_K(r − ρ û) with an
//       adaptive ρ takes over (the safeguard); the result is always the best iterate found.
#include "core/space.hpp"

namespace grains::cd {

template <int D>
using Block = Eigen::Matrix<double, D, D>;

struct LocalSettings {
    double tolerance = 1e-14; // on ‖ε‖, relative to max(‖q‖, ‖r‖, ‖u‖) of the contact
    int max_iterations = 30; // Newton iterations before the safeguard
    int fallback_iterations = 200;
};

struct LocalOutcome {
    int iterations = 0;
    bool converged = true;
};

// Projection onto K_μ (μ ≥ 0).
template <int D>
Vec<D> project_on_cone(const Vec<D>& x, double mu);

// ‖ε‖² of the natural map at r with u = W r + q already known.
template <int D>
double natural_map_residual2(const Vec<D>& r, const Vec<D>& u, double mu);

// Solves the contact in place (r: initial guess in, solution out).
// W_inverse, if given, is W⁻¹ (the 3D sticking test; computed otherwise).
LocalOutcome solve_local(const Block<2>& W, const Vec<2>& q, double mu, Vec<2>& r,
                         const LocalSettings& settings = {}, const Block<2>* W_inverse = nullptr);
LocalOutcome solve_local(const Block<3>& W, const Vec<3>& q, double mu, Vec<3>& r,
                         const LocalSettings& settings = {}, const Block<3>* W_inverse = nullptr);

} // namespace grains::cd
