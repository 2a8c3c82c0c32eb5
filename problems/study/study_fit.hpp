#pragma once
// Least-squares fits of the seed's laws to a study's measurements, each point with its error
// bars (docs/study.md, "Fits"):
//
//   linear        y = p0 + p1 x          Φ(I) = Φ_m − b I, μ*(I) = μ_s* + a I
//   proportional  y = p0 x               the flow rule V/√(gH) = β H/H_stop(θ)
//   arrest        y = p0 (p1 − x)/(x − p2)   H_stop(θ) = B (θ_M − θ)/(θ − θ_m)
//
// Weights are 1/σ² with the effective variance σ² = σ_y² + (dy/dx σ_x)² (Orear 1982: the
// errors of x, here measured too, count through the law's slope), iterated to a fixed point.
// The linear laws are solved exactly (normal equations), the arrest law by Levenberg–Marquardt.
// Parameter errors come from the covariance (JᵀWJ)⁻¹, multiplied by χ²/ν when that exceeds 1
// (Birge's ratio: the points scatter more than their error bars say, which the steady-state
// error bars of short runs often do). Points with an error in x only (arrest thresholds: θ
// bracketed, H exact) are fitted by their residuals in x: the arrest law through its inverse
// θ = (B θ_M + θ_m H)/(H + B), the others by the effective variance (exact for them).
// Points without error bars (σ_x = σ_y = 0 or not finite somewhere) are fitted unweighted,
// their errors then from the residual scatter alone.
#include "problems/study/study_file.hpp"

#include <optional>
#include <span>
#include <string>
#include <vector>

namespace grains {

struct FitPoint {
    double x = 0.0, y = 0.0;
    double sx = 0.0, sy = 0.0; // standard errors (0: none)
};

struct FitResult {
    bool ok = false;
    std::string failure; // why not ok: too few points, singular, no convergence
    std::vector<double> parameters;
    std::vector<double> errors;
    double chi2 = 0.0;     // Σ r²/σ² at the solution (unweighted: Σ r²)
    std::size_t dof = 0;   // points − parameters
    bool weighted = false; // the points had error bars
    bool scaled = false;   // errors multiplied by √(χ²/ν)
    std::size_t points = 0;
};

// The arrest thresholds of a set of runs (docs/study.md, "Arrest thresholds"): runs at
// values (x, y), each arrested or flowing; per distinct y (the thickness H), the threshold in x
// (the angle θ_stop(H)) lies between the highest arrested x and the lowest flowing x. The point
// is the middle of that bracket, its error the standard deviation of a uniform law over it
// (width/√12), y exact. A y whose runs are all arrested or all flowing gives no point, and a
// flowing run below an arrested one (the bracket reversed) a point over the reversed bracket;
// both are noted.
struct ArrestRun {
    double x = 0.0, y = 0.0;
    bool arrested = false;
};
struct ArrestThresholds {
    std::vector<FitPoint> points;
    std::vector<std::string> notes;
};
ArrestThresholds arrest_thresholds(std::span<const ArrestRun> runs);

// The law's value at x for the given parameters.
double fit_law_value(FitLaw law, std::span<const double> p, double x);

// `held`: parameters kept at the given value (engaged entries), error 0, not counted in ν.
FitResult fit_law(FitLaw law, std::span<const FitPoint> points, std::span<const double> start = {},
                  std::span<const std::optional<double>> held = {});

} // namespace grains
