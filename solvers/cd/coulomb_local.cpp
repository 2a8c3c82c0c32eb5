#include "solvers/cd/coulomb_local.hpp"

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>

namespace grains::cd {

template <int D>
Vec<D> project_on_cone(const Vec<D>& x, double mu) {
    const double n = x[0];
    const double t = x.template tail<D - 1>().norm();
    if (t <= mu * n) {
        return x; // inside K
    }
    if (mu * t <= -n) {
        return Vec<D>::Zero(); // inside the polar cone
    }
    const double a = (n + mu * t) / (1.0 + mu * mu);
    Vec<D> p;
    p[0] = a;
    p.template tail<D - 1>() = x.template tail<D - 1>() * (mu * a / t);
    return p;
}

template <int D>
double natural_map_residual2(const Vec<D>& r, const Vec<D>& u, double mu) {
    Vec<D> u_hat = u;
    u_hat[0] += mu * u.template tail<D - 1>().norm();
    const Vec<D> e = r - project_on_cone<D>(Vec<D>(r - u_hat), mu);
    return e.squaredNorm();
}

template Vec<2> project_on_cone<2>(const Vec<2>&, double);
template Vec<3> project_on_cone<3>(const Vec<3>&, double);
template double natural_map_residual2<2>(const Vec<2>&, const Vec<2>&, double);
template double natural_map_residual2<3>(const Vec<3>&, const Vec<3>&, double);

namespace {

template <int D>
double scale_of(const Vec<D>& q, const Vec<D>& r, const Vec<D>& u) {
    return std::max({q.norm(), r.norm(), u.norm(), 1e-300});
}

template <int D>
bool satisfied(const Block<D>& W, const Vec<D>& q, double mu, const Vec<D>& r, double tolerance) {
    const Vec<D> u = W * r + q;
    return std::sqrt(natural_map_residual2<D>(r, u, mu)) <= tolerance * scale_of<D>(q, r, u);
}

// Projected fixed point r ← P_K(r − ρ û), ρ halved when the residual grows (the safeguard).
template <int D>
int projected_fixed_point(const Block<D>& W, const Vec<D>& q, double mu, Vec<D>& r,
                          const LocalSettings& settings) {
    double rho = 1.0 / W.diagonal().maxCoeff();
    Vec<D> u = W * r + q;
    double best = natural_map_residual2<D>(r, u, mu);
    int k = 0;
    for (; k < settings.fallback_iterations; ++k) {
        if (std::sqrt(best) <= settings.tolerance * scale_of<D>(q, r, u)) {
            break;
        }
        Vec<D> u_hat = u;
        u_hat[0] += mu * u.template tail<D - 1>().norm();
        const Vec<D> trial = project_on_cone<D>(Vec<D>(r - rho * u_hat), mu);
        const Vec<D> u_trial = W * trial + q;
        const double e = natural_map_residual2<D>(trial, u_trial, mu);
        if (e < best) {
            r = trial;
            u = u_trial;
            best = e;
            rho *= 1.1;
        } else {
            rho *= 0.5;
            if (rho < 1e-16 / W.diagonal().maxCoeff()) {
                break;
            }
        }
    }
    return k;
}

} // namespace

LocalOutcome solve_local(const Block<2>& W, const Vec<2>& q, double mu, Vec<2>& r,
                         const LocalSettings& settings, const Block<2>*) {
    // Separation: r = 0 leaves u = q with u_N ≥ 0.
    if (q[0] >= 0.0) {
        r.setZero();
        return {1, true};
    }
    if (mu == 0.0) { // frictionless: r_T = 0, u_N = 0
        r = Vec<2>(-q[0] / W(0, 0), 0.0);
        return {1, true};
    }
    // Sticking: u = 0.
    const double det = W(0, 0) * W(1, 1) - W(0, 1) * W(1, 0);
    if (det > 0.0) {
        const Vec<2> stick((-q[0] * W(1, 1) + q[1] * W(0, 1)) / det,
                           (-q[1] * W(0, 0) + q[0] * W(1, 0)) / det);
        if (stick[0] >= 0.0 && std::abs(stick[1]) <= mu * stick[0]) {
            r = stick;
            return {1, true};
        }
    }
    // Sliding to either side: r_T = −s μ r_N, u_N = 0, and s u_T ≥ 0.
    for (const double s : {1.0, -1.0}) {
        const double denominator = W(0, 0) - s * mu * W(0, 1);
        if (!(denominator > 0.0)) {
            continue;
        }
        const double rn = -q[0] / denominator;
        const double rt = -s * mu * rn;
        const double ut = W(1, 0) * rn + W(1, 1) * rt + q[1];
        if (rn >= 0.0 && s * ut >= 0.0) {
            r = Vec<2>(rn, rt);
            return {1, true};
        }
    }
    // Only a non-symmetric or singular W can leave no case satisfied: iterate.
    const int k = projected_fixed_point<2>(W, q, mu, r, settings);
    return {1 + k, satisfied<2>(W, q, mu, r, settings.tolerance)};
}

namespace {

// Alart–Curnier function F(r) and its generalised Jacobian, with ρ_N = ρ_T = ρ.
struct AlartCurnier {
    const Block<3>& W;
    const Vec<3>& q;
    double mu;
    double rho;

    Vec<3> value(const Vec<3>& r, Block<3>* jacobian) const {
        const Vec<3> u = W * r + q;
        Vec<3> F;
        const double s = r[0] - rho * u[0];
        Eigen::RowVector3d dR = Eigen::RowVector3d::Zero(); // ∂(μ max(0, s))/∂r
        if (s > 0.0) {
            F[0] = rho * u[0];
            if (jacobian) {
                jacobian->row(0) = rho * W.row(0);
                dR = mu * (Eigen::RowVector3d(1, 0, 0) - rho * W.row(0));
            }
        } else {
            F[0] = r[0];
            if (jacobian) {
                jacobian->row(0) = Eigen::RowVector3d(1, 0, 0);
            }
        }
        const double radius = mu * std::max(s, 0.0);
        const Eigen::Vector2d tau = r.tail<2>() - rho * u.tail<2>();
        const double tau_norm = tau.norm();
        Eigen::Matrix<double, 2, 3> dtau; // ∂τ/∂r = [0 | I] − ρ W_T
        dtau << 0, 1, 0, 0, 0, 1;
        dtau -= rho * W.bottomRows<2>();
        if (tau_norm <= radius) {
            F.tail<2>() = rho * u.tail<2>();
            if (jacobian) {
                jacobian->bottomRows<2>() = rho * W.bottomRows<2>();
            }
        } else {
            const Eigen::Vector2d direction = tau / tau_norm;
            F.tail<2>() = r.tail<2>() - radius * direction;
            if (jacobian) {
                Eigen::Matrix<double, 2, 3> J;
                J << 0, 1, 0, 0, 0, 1;
                const Eigen::Matrix2d dP =
                    radius / tau_norm *
                    (Eigen::Matrix2d::Identity() - direction * direction.transpose());
                J -= direction * dR + dP * dtau;
                jacobian->bottomRows<2>() = J;
            }
        }
        return F;
    }
};

} // namespace

LocalOutcome solve_local(const Block<3>& W, const Vec<3>& q, double mu, Vec<3>& r,
                         const LocalSettings& settings, const Block<3>* W_inverse) {
    if (q[0] >= 0.0) {
        r.setZero();
        return {1, true};
    }
    if (mu == 0.0) { // frictionless: r_T = 0, u_N = 0
        r = Vec<3>(-q[0] / W(0, 0), 0.0, 0.0);
        return {1, true};
    }
    {
        // W⁻¹ by cofactors (3 × 3), unless the caller has it: W is the same for every sweep.
        const Block<3> inverse = W_inverse ? *W_inverse : Block<3>(W.inverse());
        const Vec<3> stick = -(inverse * q);
        if (stick.allFinite() && stick[0] >= 0.0 && stick.tail<2>().norm() <= mu * stick[0]) {
            r = stick;
            return {1, true};
        }
    }
    // Generalised Newton on the Alart–Curnier equations from the given r.
    if (!(r[0] > 0.0)) {
        r = Vec<3>(-q[0] / W(0, 0), 0.0, 0.0);
    }
    const double rho = 1.0 / W.diagonal().mean();
    const AlartCurnier ac{W, q, mu, rho};
    // F = 0 is the law: ‖F‖ ≤ tol (‖r‖ + ρ‖q‖) is checked against the natural map only then.
    const double q_scale = rho * q.norm();
    int k = 0;
    for (; k < settings.max_iterations; ++k) {
        Block<3> J;
        const Vec<3> F = ac.value(r, &J);
        if (F.norm() <= settings.tolerance * (r.norm() + q_scale) &&
            satisfied<3>(W, q, mu, r, settings.tolerance)) {
            return {1 + k, true};
        }
        const Eigen::PartialPivLU<Block<3>> step(J);
        const Vec<3> dr = -step.solve(F);
        if (!dr.allFinite()) {
            break;
        }
        // Armijo backtracking on ½‖F‖².
        const double phi = 0.5 * F.squaredNorm();
        double alpha = 1.0;
        Vec<3> trial = r + dr;
        for (int ls = 0; ls < 20; ++ls) {
            const double phi_trial = 0.5 * ac.value(trial, nullptr).squaredNorm();
            if (phi_trial <= (1.0 - 1e-4 * alpha) * phi) {
                break;
            }
            alpha *= 0.5;
            trial = r + alpha * dr;
        }
        r = trial;
    }
    if (satisfied<3>(W, q, mu, r, settings.tolerance)) {
        return {1 + k, true};
    }
    const int extra = projected_fixed_point<3>(W, q, mu, r, settings);
    return {1 + k + extra, satisfied<3>(W, q, mu, r, settings.tolerance)};
}

} // namespace grains::cd
