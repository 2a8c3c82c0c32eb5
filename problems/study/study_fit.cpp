#include "problems/study/study_fit.hpp"

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

namespace grains {

namespace {

// The function whose residuals a fit minimises: the law y(x), or, for the arrest law on points
// with errors in x only, its inverse x(y) = (p0 p1 + p2 y)/(y + p0), θ_stop(H) =
// (B θ_M + θ_m H)/(H + B), fitted to the points with their axes exchanged. The effective
// variance linearises the law about each point, which fails near its asymptote x = p2 (the
// plateau of thick layers at θ_stop ≈ θ_m): there the weights (dy/dx σ_x)⁻² vanish and χ²
// falls without bound as p2 reaches the points; the residual in x is the exact one.
struct Model {
    FitLaw law;
    bool inverse = false;
    std::vector<bool> held; // parameters kept at their start value

    // Decouples the held parameters from the normal equations a δp = b: their step is 0.
    void hold(Eigen::MatrixXd& a, Eigen::VectorXd* b) const {
        for (std::size_t j = 0; j < held.size(); ++j) {
            if (held[j]) {
                const auto k = static_cast<Eigen::Index>(j);
                a.row(k).setZero();
                a.col(k).setZero();
                a(k, k) = 1.0;
                if (b != nullptr) {
                    (*b)(k) = 0.0;
                }
            }
        }
    }

    double value(std::span<const double> p, double x) const {
        return inverse ? (p[0] * p[1] + p[2] * x) / (x + p[0]) : fit_law_value(law, p, x);
    }

    // ∂value/∂p at x, one entry per parameter.
    Eigen::VectorXd gradient(std::span<const double> p, double x) const {
        Eigen::VectorXd g(static_cast<Eigen::Index>(p.size()));
        if (inverse) {
            const double u = x + p[0];
            g << x * (p[1] - p[2]) / (u * u), p[0] / u, x / u;
            return g;
        }
        switch (law) {
        case FitLaw::linear:
            g << 1.0, x;
            break;
        case FitLaw::proportional:
            g << x;
            break;
        case FitLaw::arrest: {
            const double u = x - p[2];
            g << (p[1] - x) / u, p[0] / u, p[0] * (p[1] - x) / (u * u);
            break;
        }
        }
        return g;
    }

    // d value/dx at x: what an error of x becomes in y.
    double slope(std::span<const double> p, double x) const {
        if (inverse) {
            return p[0] * (p[2] - p[1]) / ((x + p[0]) * (x + p[0]));
        }
        switch (law) {
        case FitLaw::linear:
            return p[1];
        case FitLaw::proportional:
            return p[0];
        case FitLaw::arrest:
            return -p[0] * (p[1] - p[2]) / ((x - p[2]) * (x - p[2]));
        }
        return 0.0;
    }

    // The arrest law is defined for x > p2 only (θ above θ_m), its inverse for y > −p0.
    bool in_domain(std::span<const double> p, std::span<const FitPoint> points) const {
        if (law != FitLaw::arrest) {
            return true;
        }
        return std::all_of(points.begin(), points.end(), [&](const FitPoint& q) {
            return inverse ? q.x + p[0] > 0.0 : q.x > p[2];
        });
    }
};

double chi2_of(const Model& model, std::span<const double> p, std::span<const FitPoint> points,
               const std::vector<double>& weight) {
    if (!model.in_domain(p, points)) {
        return std::numeric_limits<double>::infinity();
    }
    double chi2 = 0.0;
    for (std::size_t k = 0; k < points.size(); ++k) {
        const double r = points[k].y - model.value(p, points[k].x);
        chi2 += weight[k] * r * r;
    }
    return std::isfinite(chi2) ? chi2 : std::numeric_limits<double>::infinity();
}

std::vector<double> start_values(FitLaw law, std::span<const FitPoint> points) {
    if (law != FitLaw::arrest) {
        return std::vector<double>(fit_parameter_count(law), 0.0);
    }
    // θ_m a little below the smallest angle, θ_M above the largest, B by least squares on
    // the shape (p1 − x)/(x − p2) they give.
    double lo = points.front().x, hi = points.front().x;
    for (const FitPoint& q : points) {
        lo = std::min(lo, q.x);
        hi = std::max(hi, q.x);
    }
    const double span = std::max(hi - lo, 1e-3 * std::max(1.0, std::abs(hi)));
    std::vector<double> p{1.0, hi + 0.5 * span, lo - 0.1 * span};
    double num = 0.0, den = 0.0;
    for (const FitPoint& q : points) {
        const double shape = (p[1] - q.x) / (q.x - p[2]);
        num += q.y * shape;
        den += shape * shape;
    }
    p[0] = den > 0.0 ? num / den : 1.0;
    return p;
}

// Levenberg–Marquardt at fixed weights; returns false when it cannot decrease χ² to a
// stationary point in the iterations allowed.
bool minimise(const Model& model, std::span<const FitPoint> points,
              const std::vector<double>& weight, std::vector<double>& p) {
    const auto m = static_cast<Eigen::Index>(p.size());
    double chi2 = chi2_of(model, p, points, weight);
    if (!std::isfinite(chi2)) {
        return false;
    }
    double lambda = 1e-3;
    for (int iteration = 0; iteration < 500; ++iteration) {
        Eigen::MatrixXd a = Eigen::MatrixXd::Zero(m, m);
        Eigen::VectorXd b = Eigen::VectorXd::Zero(m);
        for (std::size_t k = 0; k < points.size(); ++k) {
            const Eigen::VectorXd g = model.gradient(p, points[k].x);
            const double r = points[k].y - model.value(p, points[k].x);
            a += weight[k] * g * g.transpose();
            b += weight[k] * r * g;
        }
        model.hold(a, &b);
        bool accepted = false;
        while (lambda < 1e16) {
            Eigen::MatrixXd damped = a;
            damped.diagonal() += lambda * a.diagonal().cwiseMax(1e-300);
            const Eigen::VectorXd step = damped.ldlt().solve(b);
            std::vector<double> trial(p);
            for (Eigen::Index j = 0; j < m; ++j) {
                trial[static_cast<std::size_t>(j)] += step(j);
            }
            const double c = chi2_of(model, trial, points, weight);
            if (c <= chi2) {
                const double change = chi2 - c;
                const double size = step.norm();
                p = trial;
                chi2 = c;
                lambda = std::max(lambda / 10.0, 1e-12);
                accepted = true;
                double scale = 0.0;
                for (double v : p) {
                    scale = std::max(scale, std::abs(v));
                }
                if (change <= 1e-14 * std::max(chi2, 1e-300) || size <= 1e-13 * (1.0 + scale)) {
                    return true;
                }
                break;
            }
            lambda *= 10.0;
        }
        if (!accepted) {
            // No step decreases χ²: a minimum to round-off.
            return true;
        }
    }
    return false;
}

} // namespace

ArrestThresholds arrest_thresholds(std::span<const ArrestRun> runs) {
    ArrestThresholds out;
    std::vector<double> ys;
    for (const ArrestRun& r : runs) {
        if (std::find(ys.begin(), ys.end(), r.y) == ys.end()) {
            ys.push_back(r.y);
        }
    }
    std::sort(ys.begin(), ys.end());
    const auto text = [](double v) {
        std::ostringstream s;
        s << v;
        return s.str();
    };
    for (double y : ys) {
        double arrested = -std::numeric_limits<double>::infinity();
        double flowing = std::numeric_limits<double>::infinity();
        for (const ArrestRun& r : runs) {
            if (r.y == y && r.arrested) {
                arrested = std::max(arrested, r.x);
            } else if (r.y == y) {
                flowing = std::min(flowing, r.x);
            }
        }
        if (!std::isfinite(arrested) || !std::isfinite(flowing)) {
            out.notes.push_back("y = " + text(y) + ": every run " +
                                (std::isfinite(arrested) ? "arrested" : "flowed") +
                                ", no threshold bracketed");
            continue;
        }
        if (flowing < arrested) {
            out.notes.push_back("y = " + text(y) + ": a run flowed at x = " + text(flowing) +
                                " below one arrested at x = " + text(arrested));
        }
        out.points.push_back(
            {0.5 * (arrested + flowing), y, std::abs(flowing - arrested) / std::sqrt(12.0), 0.0});
    }
    return out;
}

double fit_law_value(FitLaw law, std::span<const double> p, double x) {
    switch (law) {
    case FitLaw::linear:
        return p[0] + p[1] * x;
    case FitLaw::proportional:
        return p[0] * x;
    case FitLaw::arrest:
        return p[0] * (p[1] - x) / (x - p[2]);
    }
    return 0.0;
}

FitResult fit_law(FitLaw law, std::span<const FitPoint> points, std::span<const double> start,
                  std::span<const std::optional<double>> held) {
    FitResult result;
    const std::size_t m = fit_parameter_count(law);
    std::size_t free = m;
    for (const std::optional<double>& h : held) {
        free -= h.has_value() ? 1 : 0;
    }
    result.points = points.size();
    if (points.size() < free) {
        result.failure =
            std::to_string(points.size()) + " points for " + std::to_string(free) + " parameters";
        return result;
    }
    result.dof = points.size() - free;
    const auto positive = [](double s) { return std::isfinite(s) && s > 0.0; };
    const bool y_errors = std::all_of(points.begin(), points.end(),
                                      [&](const FitPoint& q) { return positive(q.sy); });
    result.weighted = std::all_of(points.begin(), points.end(), [&](const FitPoint& q) {
        return positive(q.sy) || (positive(q.sx) && std::isfinite(q.sy));
    });
    std::vector<double> p =
        start.empty() ? start_values(law, points) : std::vector<double>(start.begin(), start.end());
    // Errors in x only: the arrest law by its inverse (Model), the points' axes exchanged; the
    // other laws by the effective variance, from an unweighted first pass that gives the slope
    // (for a straight line the two are the same residual).
    Model model{law, law == FitLaw::arrest && result.weighted && !y_errors, std::vector<bool>(m)};
    for (std::size_t j = 0; j < held.size() && j < m; ++j) {
        if (held[j]) {
            p[j] = *held[j];
            model.held[j] = true;
        }
    }
    std::vector<FitPoint> fitted(points.begin(), points.end());
    if (model.inverse) {
        for (FitPoint& q : fitted) {
            q = {q.y, q.x, 0.0, q.sx};
        }
    }
    const bool first_weighted = y_errors || model.inverse;
    std::vector<double> weight(points.size(), 1.0);
    // Effective variance: the weights depend on the slope at the solution, which depends on the
    // weights; a few passes reach the fixed point to far below the error bars.
    for (int pass = 0; pass < (result.weighted ? 6 : 1); ++pass) {
        if (result.weighted && (pass > 0 || first_weighted)) {
            for (std::size_t k = 0; k < fitted.size(); ++k) {
                const double sx = std::isfinite(fitted[k].sx) ? fitted[k].sx : 0.0;
                const double s = pass == 0 ? 0.0 : model.slope(p, fitted[k].x) * sx;
                weight[k] = 1.0 / (fitted[k].sy * fitted[k].sy + s * s);
            }
        }
        if (!minimise(model, fitted, weight, p)) {
            result.failure = "no convergence (try other start values)";
            return result;
        }
    }
    result.chi2 = chi2_of(model, p, fitted, weight);
    const auto n = static_cast<Eigen::Index>(m);
    Eigen::MatrixXd a = Eigen::MatrixXd::Zero(n, n);
    for (std::size_t k = 0; k < fitted.size(); ++k) {
        const Eigen::VectorXd g = model.gradient(p, fitted[k].x);
        a += weight[k] * g * g.transpose();
    }
    model.hold(a, nullptr);
    const Eigen::FullPivLU<Eigen::MatrixXd> lu(a);
    if (!lu.isInvertible()) {
        result.failure = "the points do not determine the parameters (singular normal matrix)";
        return result;
    }
    Eigen::MatrixXd covariance = lu.inverse();
    const double reduced = result.dof > 0 ? result.chi2 / static_cast<double>(result.dof)
                                          : std::numeric_limits<double>::quiet_NaN();
    if (!result.weighted) {
        covariance *= result.dof > 0 ? reduced : std::numeric_limits<double>::quiet_NaN();
    } else if (result.dof > 0 && reduced > 1.0) {
        covariance *= reduced;
        result.scaled = true;
    }
    result.parameters = p;
    for (Eigen::Index j = 0; j < n; ++j) {
        result.errors.push_back(model.held[static_cast<std::size_t>(j)]
                                    ? 0.0
                                    : std::sqrt(std::max(covariance(j, j), 0.0)));
    }
    result.ok = true;
    return result;
}

} // namespace grains
