#pragma once
// The frictional contact problem of one cd step, matrix-free through the bodies
// (solver.hpp's Problem interface; docs/theory/cd.md).
//
// Bodies are the grains (fixed ones have 1/m = 1/I = 0 and keep their imposed velocity); walls
// are not bodies: their contact point velocity enters as a constant. For active contact c
// between grain i and body j, with local frame F_c (rows n, t[, t₂]) and lever arms a_i, a_j
// (contact point minus centre):
//
//     u_c = F_c [(v_j + ω_j × a_j) − (v_i + ω_i × a_i)]          relative velocity, local
//     U_c = S_c ∘ (u_c + F_c J_c + E_c ∘ u_c⁻)                   Newton's formal velocity,
//           S_c = 1/(1 + e) and E_c = e per component (e_N normal, e_T tangential),
//           J_c the velocity jump of body j's periodic image in a moving cell
//           (core/cell.hpp; zero otherwise), u_c⁻ = u_c + F_c J_c at the beginning of the step
//     a percussion r_c (local, exerted by i on j) changes the bodies by
//     v_j += P/m_j, ω_j += I_j⁻¹ a_j × P, v_i −= P/m_i, ω_i −= I_i⁻¹ a_i × P,  P = F_cᵀ r_c.
//
// So U = W̃ r + q̃ with W̃ = S ∘ (H M⁻¹ Hᵀ) never formed: velocity(c) reads the four body
// velocities, apply(c, Δr) writes them. The diagonal blocks W̃_cc are formed once per step.
//
// The driven boundary (docs/theory/cd.md, "Driven boundaries"). A rigid body with a force axis
// and a load-controlled wall are the slots n, n + 1, … after the n grains: they translate only
// (ω = 0, no lever arm), with a D × D compliance C_s in place of 1/m:
//     body   C_s = diag(c_a) over its force axes (0 on velocity axes),
//     wall   C_s = c n nᵀ (its tangential velocity imposed),
// c = LoadResponse::compliance(Δt) (1/(g_p Δt) for a servo, 1/M for a mass), and v_free of the
// slot is LoadResponse::free_velocity on those axes, the imposed velocity on the others. Such a
// slot is always the second body j of its contacts (the contact is turned round when its grain
// was the first: both bodies exchanged and F_c → −F_c leave u_c, r_c and W̃_cc unchanged), so
// that i is always a grain and the grain–grain path of apply() pays one comparison, as it did
// for walls. A body whose motion is wholly imposed is not a slot: its contacts are wall-like
// (j = no_body), the contact point moving with the body's velocity over the step.
#include "solvers/cd/coulomb_local.hpp"

#include <cstdint>
#include <limits>
#include <span>
#include <vector>

namespace grains::cd {

template <int D>
struct BodyProblem {
    static constexpr std::uint32_t no_body = std::numeric_limits<std::uint32_t>::max();

    // Bodies: the grains by grain index, then the driven boundary's slots (n + s).
    std::vector<Vec<D>> v, v_free;  // (n + slots) velocity now, and with no percussion
    std::vector<Spin<D>> w, w_free; // (n + slots) zero for slots
    std::vector<double> inverse_mass, inverse_inertia; // (n + slots) zero for slots
    std::uint32_t grains = 0;                          // n: the first slot
    std::vector<Block<D>> compliance;                  // (slots) C_s

    // Active contacts, by problem index.
    std::vector<std::uint32_t> i, j; // j = no_body for a wall
    std::vector<Block<D>> frame;     // rows n, t (, t₂)
    std::vector<Vec<D>> arm_i, arm_j;
    std::vector<Vec<D>> wall_velocity;      // contact point velocity of a wall (space frame)
    std::vector<Vec<D>> scale;              // S = 1/(1 + e) per component
    std::vector<Vec<D>> constant_term;      // F J + E ∘ u⁻ (u⁻ with the jump J)
    std::vector<Block<D>> delassus;         // W̃_cc
    std::vector<Block<D>> delassus_inverse; // W̃_cc⁻¹
    std::vector<Vec<D>> free;               // q̃_c
    std::vector<double> mu;

    std::size_t size() const { return i.size(); }

    // Relative velocity u_c (local) for the current body velocities.
    Vec<D> relative(std::uint32_t c) const {
        const std::uint32_t a = i[c], b = j[c];
        const Vec<D> vi = v[a] + cross(w[a], arm_i[c]);
        const Vec<D> vj = b == no_body ? wall_velocity[c] : Vec<D>(v[b] + cross(w[b], arm_j[c]));
        return frame[c] * (vj - vi);
    }

    const Block<D>& block(std::uint32_t c) const { return delassus[c]; }
    const Block<D>& block_inverse(std::uint32_t c) const { return delassus_inverse[c]; }
    double friction(std::uint32_t c) const { return mu[c]; }
    Vec<D> velocity(std::uint32_t c) const {
        return scale[c].cwiseProduct(relative(c) + constant_term[c]);
    }
    Vec<D> free_velocity(std::uint32_t c) const { return free[c]; }
    Vec<D> gain(std::uint32_t c) const { return scale[c].cwiseInverse(); }
    // The size (1-norms) of the terms of velocity(c), whose difference U_c is: what its
    // round-off is relative to (solver.hpp).
    double roundoff(std::uint32_t c) const {
        const std::uint32_t a = i[c], b = j[c];
        auto l1 = [](const Vec<D>& x) { return x.cwiseAbs().sum(); };
        double size = l1(v[a]) + l1(cross(w[a], arm_i[c]));
        size += b == no_body ? l1(wall_velocity[c]) : l1(v[b]) + l1(cross(w[b], arm_j[c]));
        return scale[c].maxCoeff() * (size + l1(constant_term[c]));
    }

    void apply(std::uint32_t c, const Vec<D>& dr) {
        const Vec<D> P = frame[c].transpose() * dr;
        const std::uint32_t a = i[c], b = j[c];
        v[a] -= inverse_mass[a] * P;
        w[a] -= inverse_inertia[a] * cross(arm_i[c], P);
        if (b < grains) {
            v[b] += inverse_mass[b] * P;
            w[b] += inverse_inertia[b] * cross(arm_j[c], P);
        } else if (b != no_body) {
            v[b] += compliance[b - grains] * P;
        }
    }

    void reset(std::span<const std::uint32_t> contacts) {
        for (const std::uint32_t c : contacts) {
            v[i[c]] = v_free[i[c]];
            w[i[c]] = w_free[i[c]];
            if (j[c] != no_body) {
                v[j[c]] = v_free[j[c]];
                w[j[c]] = w_free[j[c]];
            }
        }
    }

    // W_cc = F (K_i + K_j) Fᵀ with K_b = I/m_b + [a_b]×ᵀ[a_b]×/I_b (3D), I/m_b + a⊥a⊥ᵀ/I_b (2D),
    // K_s = C_s for a slot: the response of u_c to r_c alone.
    Block<D> contact_delassus(std::uint32_t c) const {
        Block<D> K = Block<D>::Zero();
        auto add = [&K](double im, double ii, const Vec<D>& a) {
            K.diagonal().array() += im;
            if constexpr (D == 2) {
                const Vec<2> perp(-a.y(), a.x());
                K += ii * perp * perp.transpose();
            } else {
                K += ii * (a.squaredNorm() * Block<3>::Identity() - a * a.transpose());
            }
        };
        add(inverse_mass[i[c]], inverse_inertia[i[c]], arm_i[c]);
        if (j[c] < grains) {
            add(inverse_mass[j[c]], inverse_inertia[j[c]], arm_j[c]);
        } else if (j[c] != no_body) {
            K += compliance[j[c] - grains];
        }
        return frame[c] * K * frame[c].transpose();
    }
};

// A local frame from the normal: rows n, t (2D: t = n rotated by +90°), or n, t₁, t₂ with t₁
// built from the axis least aligned with n (deterministic, continuous away from ties).
template <int D>
inline Block<D> contact_frame(const Vec<D>& n) {
    Block<D> F;
    F.row(0) = n.transpose();
    if constexpr (D == 2) {
        F.row(1) = Vec<2>(-n.y(), n.x()).transpose();
    } else {
        int k = 0;
        if (std::abs(n[1]) < std::abs(n[k])) {
            k = 1;
        }
        if (std::abs(n[2]) < std::abs(n[k])) {
            k = 2;
        }
        const Vec<3> t1 = n.cross(Vec<3>::Unit(k)).normalized();
        F.row(1) = t1.transpose();
        F.row(2) = n.cross(t1).transpose();
    }
    return F;
}

} // namespace grains::cd
