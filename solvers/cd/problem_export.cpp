#include "solvers/cd/problem_export.hpp"

#include "solvers/cd/fclib_io.hpp"

#include <Eigen/SparseCore>

#include <map>
#include <stdexcept>

namespace grains::cd {

template <int D>
void export_fclib(const BodyProblem<D>& p, const std::filesystem::path& path,
                  const std::string& title) {
    constexpr int R = Rotation<D>::spin_components;
    constexpr int dofs_per_body = D + R;
    const std::size_t m = p.size();
    if (!p.compliance.empty()) {
        // The slots of the driven boundary have a D × D compliance, not the diagonal M⁻¹ below
        // (ContactDynamics refuses fclib_dump for such scenes).
        throw std::invalid_argument("export_fclib: the problem has driven-boundary slots");
    }
    // Free bodies touched by an active contact, numbered in grain order.
    std::map<std::uint32_t, int> dof;
    for (std::size_t c = 0; c < m; ++c) {
        for (const std::uint32_t b : {p.i[c], p.j[c]}) {
            if (b != BodyProblem<D>::no_body && p.inverse_mass[b] > 0.0) {
                dof.emplace(b, 0);
            }
        }
    }
    int next = 0;
    for (auto& [body, first] : dof) {
        first = next;
        next += dofs_per_body;
    }
    const int dofs = next;
    const int rows = static_cast<int>(D * m);

    // H (dofs × rows) and M⁻¹ (diagonal).
    std::vector<Eigen::Triplet<double>> h;
    auto add_body = [&](std::uint32_t b, const Vec<D>& arm, const Vec<D>& direction, int column,
                        double sign) {
        const auto it = dof.find(b);
        if (it == dof.end()) {
            return;
        }
        for (int a = 0; a < D; ++a) {
            h.emplace_back(it->second + a, column, sign * direction[a]);
        }
        // u = F_a · (ω × a) = ω · (a × F_a).
        if constexpr (D == 2) {
            h.emplace_back(it->second + D, column, sign * cross(arm, direction));
        } else {
            const Vec<3> lever = arm.cross(direction);
            for (int a = 0; a < 3; ++a) {
                h.emplace_back(it->second + D + a, column, sign * lever[a]);
            }
        }
    };
    for (std::size_t c = 0; c < m; ++c) {
        for (int a = 0; a < D; ++a) {
            const Vec<D> direction = p.frame[c].row(a).transpose();
            const int column = static_cast<int>(D * c) + a;
            add_body(p.i[c], p.arm_i[c], direction, column, -1.0);
            if (p.j[c] != BodyProblem<D>::no_body) {
                add_body(p.j[c], p.arm_j[c], direction, column, +1.0);
            }
        }
    }
    Eigen::SparseMatrix<double> H(dofs, rows);
    H.setFromTriplets(h.begin(), h.end());
    Eigen::VectorXd inverse_m(dofs), m_diag(dofs), v_free(dofs);
    for (const auto& [b, first] : dof) {
        for (int a = 0; a < D; ++a) {
            inverse_m[first + a] = p.inverse_mass[b];
            v_free[first + a] = p.v_free[b][a];
        }
        for (int a = 0; a < R; ++a) {
            inverse_m[first + D + a] = p.inverse_inertia[b];
            if constexpr (D == 2) {
                v_free[first + D] = p.w_free[b];
            } else {
                v_free[first + D + a] = p.w_free[b][a];
            }
        }
    }
    m_diag = inverse_m.cwiseInverse();

    // Local form: W̃ = S ∘ (Hᵀ M⁻¹ H), q̃ = the problem's free velocities.
    Eigen::VectorXd S(rows);
    for (std::size_t c = 0; c < m; ++c) {
        S.segment<D>(static_cast<Eigen::Index>(D * c)) = p.scale[c];
    }
    const Eigen::SparseMatrix<double> W =
        S.asDiagonal() * (Eigen::SparseMatrix<double>(H.transpose()) * inverse_m.asDiagonal() * H);
    FclibProblem local;
    local.dimension = D;
    local.contacts = m;
    for (int k = 0; k < W.outerSize(); ++k) {
        for (Eigen::SparseMatrix<double>::InnerIterator it(W, k); it; ++it) {
            local.W.push_back({static_cast<int>(it.row()), static_cast<int>(it.col()), it.value()});
        }
    }
    for (std::size_t c = 0; c < m; ++c) {
        for (int a = 0; a < D; ++a) {
            local.q.push_back(p.free[c][a]);
        }
        local.mu.push_back(p.mu[c]);
    }

    // Global form, when S is a scalar per contact: H' = H S, w = q̃ − H'ᵀ v_free.
    bool scalar_scale = true;
    for (std::size_t c = 0; c < m; ++c) {
        scalar_scale = scalar_scale && (p.scale[c].array() == p.scale[c][0]).all();
    }
    FclibGlobal global;
    if (scalar_scale) {
        const Eigen::SparseMatrix<double> Hs = H * S.asDiagonal();
        global.dimension = D;
        global.dofs = dofs;
        global.rows_local = rows;
        for (int k = 0; k < dofs; ++k) {
            global.M.push_back({k, k, m_diag[k]});
        }
        for (int k = 0; k < Hs.outerSize(); ++k) {
            for (Eigen::SparseMatrix<double>::InnerIterator it(Hs, k); it; ++it) {
                global.H.push_back(
                    {static_cast<int>(it.row()), static_cast<int>(it.col()), it.value()});
            }
        }
        const Eigen::VectorXd f = m_diag.cwiseProduct(v_free);
        global.f.assign(f.data(), f.data() + dofs);
        const Eigen::VectorXd q = Eigen::Map<const Eigen::VectorXd>(local.q.data(), rows);
        const Eigen::VectorXd w = q - Eigen::SparseMatrix<double>(Hs.transpose()) * v_free;
        global.w.assign(w.data(), w.data() + rows);
        global.mu = local.mu;
    }
    write_fclib(path, local, scalar_scale ? &global : nullptr, title,
                "written by grains (cd): local form U = W r + q, Newton formal velocities");
}

template void export_fclib<2>(const BodyProblem<2>&, const std::filesystem::path&,
                              const std::string&);
template void export_fclib<3>(const BodyProblem<3>&, const std::filesystem::path&,
                              const std::string&);

} // namespace grains::cd
