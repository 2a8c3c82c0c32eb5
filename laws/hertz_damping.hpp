#pragma once
// Viscous damping for the Hertz law that returns a requested restitution (Tsuji, Tanaka &
// Ishida 1992, Powder Technology 71, "Lagrangian numerical simulation of plug flow…"):
//
//     F_N = k h^{3/2} + α h^{1/4} dh/dt,     α = c √(m* k),     k = (4/3) E* √R*,
//
// while the contact lasts (h > 0: the contact ends when h returns to 0, the force may turn
// slightly attractive just before). Scaling h = H x, t = (H/v) τ with H = (m* v²/k)^{2/5} turns
// the binary impact at approach speed v into
//
//     x'' = −x^{3/2} − c x^{1/4} x',     x(0) = 0, x'(0) = 1,     e_N = −x'(τ_end),
//
// with no trace of v, m*, k: e_N depends on c alone. This is the documented mapping: the
// dimensionless impact is integrated (RK4, dτ = 5·10⁻⁵, about 6·10⁴ steps, end by linear
// interpolation of the crossing x = 0; e_N to 3·10⁻⁷) and e_N(c), smooth and decreasing, is
// inverted by regula falsi (|e_N(c) − e_N| < 10⁻¹⁰, a few integrations once per run). The
// restitution of a binary collision then equals the requested one to the accuracy of the md
// time integration (tested to 1 % as the issue asks, met far tighter).
//
// The mapping is for c ≥ 0 and 0 < e_N ≤ 1; e_N = 0 cannot be reached by a viscous force
// (the contact would never end), requests below min_restitution are refused.
namespace grains::hertz_damping {

inline constexpr double min_restitution = 0.01;

// e_N of the dimensionless impact for the damping coefficient c ≥ 0.
double restitution(double c);

// The coefficient c with |restitution(c) − e| < 1e-10; e in [min_restitution, 1].
double coefficient(double restitution);

} // namespace grains::hertz_damping
