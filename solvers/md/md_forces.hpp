#pragma once
// The contact forces of one md step (docs/theory/md.md).
//
// For a contact c between grain i and body j (a grain, or a wall), at overlap h > 0:
//   geometry   ℓ = x_j + offset_c − x_i, n = ℓ/|ℓ|, h = R_i + R_j − |ℓ|        (grain j)
//              n = −n_w, h = R_i − (x_i − p_w)·n_w                               (wall w)
//   lever arms a_i = R_i − h/2, a_j = R_j − h/2 (the contact point is mid-overlap)
//   velocity   u = v_j − v_i − (a_j ω_j + a_i ω_i) × n   of j relative to i at the contact point,
//              ḣ = −u·n, u_t = u − (u·n) n
//   normal     linear: F_N^e = k_n h,          F_N^v = α_c ḣ           (α_c = ζ 2√(m* k_n))
//              Hertz:  F_N^e = k_c h^{3/2},     F_N^v = α_c h^{1/4} ḣ   (α_c = c √(m* k_c))
//              cohesion (2D): F^C = −γ √(d* h)   (conservative: part of the elastic force)
//   tangential F_T ← transport(F_T) − k_t u_t Δt, k_t = K_T (linear) or k_t,c √h (Mindlin),
//              then projected on ‖F_T‖ ≤ μ max(F_N^e + F^C, 0)   (elastic parts only)
//   force      f = (F_N^e + F_N^v + F^C) n + F_T, exerted by i on j; torques
//              τ_i = −a_i n × F_T,  τ_j = −a_j n × F_T.
// The contact lasts while h > 0 (the force may be slightly attractive at its end): the
// closed forms of laws/linear_dashpot.hpp and the mapping of laws/hertz_damping.hpp are for that
// convention.
//
// Energies. The elastic energy of a contact is k_n h²/2 or (2/5) k_c h^{5/2}, plus
// −(2/3) γ √d* h^{3/2} with cohesion, plus ‖F_T‖²/(2 k_t). Dissipation: α ḣ² Δt (viscous, with
// the Hertz factor h^{1/4}) and, when the Coulomb projection acts, the friction work ‖F_T‖ times
// the plastic slip ‖F_T^trial − F_T‖/k_t. Work of the boundary (walls and fixed grains, whose
// motion is imposed): −f·v_j^c Δt for a contact of a free grain i with a boundary body j (f·v_i^c
// Δt when the boundary body is i). Each contact adds its dissipation and boundary work to grain i's
// accumulators, so that the totals are sums in a fixed order whatever the threads.
//
// Order. The loop runs over grains i, each over its contacts in key order (grains j, then walls);
// grain i's own sums are kept in registers and written once; what goes to j (f_c, τ_j,c) is
// stored per contact and gathered by j afterwards (MolecularDynamics::gather_and_kick). No two
// threads write the same memory, and every sum has the same order for any thread count.
#include "core/contact_network.hpp"
#include "core/scene.hpp"
#include "laws/coulomb.hpp"
#include "laws/tangential_history.hpp"

#include <cmath>
#include <cstdint>
#include <vector>

namespace grains {

// Per-grain arrays of md (n entries each).
template <int D>
struct MdGrains {
    std::vector<double> radius;
    std::vector<double> inverse_mass;    // 0 for fixed grains
    std::vector<double> inverse_inertia; // 0 for fixed grains
    std::vector<Vec<D>> force;           // total force of the last evaluation
    std::vector<Spin<D>> torque;         // total torque of the last evaluation
    std::vector<Vec<D>> reference;       // position at the last neighbour rebuild
    std::vector<Vec<D>> velocity;        // velocity the contacts see (see MolecularDynamics)
    std::vector<Spin<D>> spin;           // angular velocity the contacts see
    std::vector<double> dissipated;      // energy dissipated by grain i's contacts, cumulated
    std::vector<double> boundary_work;   // work of the boundary on grain i's contacts, cumulated
};

// Per-contact arrays of md, in the network's order (contact c of grain i in [first[i], first[i+1]).
template <int D>
struct MdContacts {
    std::vector<std::uint32_t> first;         // (n + 1)
    std::vector<std::uint32_t> j_first;       // (n + 1) transposed index: grain-grain contacts of j
    std::vector<std::uint32_t> j_contacts;    // (grain–grain contacts) contact indices, ascending
    std::vector<std::uint32_t> body;          // (m) j: grain, or n + w
    std::vector<Vec<D>> offset;               // (m) shift ⊙ L, fixed between rebuilds
    std::vector<double> damping;              // (m) α_c
    std::vector<double> normal_stiffness;     // (m) Hertz k_c (linear: k_n)
    std::vector<double> tangential_stiffness; // (m) K_T (linear) or k_t,c (Mindlin)
    std::vector<double> cohesion;             // (m) γ √d*
    std::vector<Vec<D>> normal;               // (m) n of the last evaluation, carried
    std::vector<Spin<D>> torque_j;            // (m) τ_j of the last evaluation
    std::vector<double> overlap;              // (m) h of the last evaluation (0 when open)
    std::vector<double> elastic_energy;       // (m) of the last evaluation
};

struct MdStepContext {
    double dt = 0.0;      // the time step (for the tangential transport)
    double elapsed = 0.0; // time since the previous evaluation: Δt, or 0 at the start
    double friction = 0.0;
};

// Forces of grain i's contacts; writes force[i], torque[i] (i's share) and the per-contact data.
template <int D, NormalLaw Law, bool Cohesive>
inline void contact_forces_of(std::uint32_t i, const Scene<D>& scene, const State<D>& state,
                              const MdStepContext& ctx, MdGrains<D>& grains,
                              MdContacts<D>& contacts, ContactNetwork<D>& network) {
    const std::size_t n = state.position.size();
    const Vec<D> xi = state.position[i];
    // Two velocities: the half-step one v_{k+1/2} = (x_{k+1} − x_k)/Δt moves the tangential
    // spring by the actual relative displacement (the energy balance then closes to O(Δt²));
    // the estimate v_{k+1/2} + F_k Δt/2m of v_{k+1} drives the dashpot (restitution O(Δt²)).
    const Vec<D> vi = state.velocity[i];
    const Spin<D> wi = state.angular_velocity[i];
    const Vec<D> vi_end = grains.velocity[i];
    const Spin<D> wi_end = grains.spin[i];
    const double ri = grains.radius[i];
    const bool i_free = grains.inverse_mass[i] > 0.0;
    Vec<D> force = i_free ? Vec<D>(scene.gravity / grains.inverse_mass[i]) : Vec<D>::Zero();
    Spin<D> torque = zero_spin<D>();
    double dissipated = 0.0, boundary_work = 0.0;

    std::span<Vec<D>> f_out = network.force();
    std::span<Vec<D>> history = network.tangential_history();
    std::span<ContactStatus> status = network.status();

    for (std::uint32_t c = contacts.first[i]; c < contacts.first[i + 1]; ++c) {
        const std::uint32_t j = contacts.body[c];
        const bool wall = j >= n;
        Vec<D> nrm;
        double h;
        Vec<D> vj, vj_end;
        Spin<D> wj, wj_end;
        double rj;
        bool j_free;
        if (!wall) {
            const Vec<D> l = state.position[j] + contacts.offset[c] - xi;
            rj = grains.radius[j];
            const double reach = ri + rj;
            const double l2 = l.squaredNorm();
            if (l2 >= reach * reach) {
                status[c] = ContactStatus::open;
                f_out[c].setZero();
                contacts.torque_j[c] = zero_spin<D>();
                contacts.overlap[c] = 0.0;
                contacts.elastic_energy[c] = 0.0;
                continue;
            }
            const double dist = std::sqrt(l2);
            nrm = l / dist;
            h = reach - dist;
            vj = state.velocity[j];
            wj = state.angular_velocity[j];
            vj_end = grains.velocity[j];
            wj_end = grains.spin[j];
            j_free = grains.inverse_mass[j] > 0.0;
        } else {
            const std::size_t w = j - n;
            const Wall<D>& wl = scene.walls[w];
            const double distance = (xi - state.wall_point[w]).dot(wl.normal);
            h = ri - distance;
            if (h <= 0.0) {
                status[c] = ContactStatus::open;
                f_out[c].setZero();
                contacts.overlap[c] = 0.0;
                contacts.elastic_energy[c] = 0.0;
                continue;
            }
            nrm = -wl.normal;
            rj = 0.0;
            vj = wl.velocity;
            wj = zero_spin<D>();
            vj_end = vj;
            wj_end = wj;
            j_free = false;
        }
        const double ai = ri - 0.5 * h;
        const double aj = wall ? 0.0 : rj - 0.5 * h;
        const Vec<D> vci = vi + cross(wi, nrm) * ai; // v_i + ω_i × (a_i n)
        const Vec<D> vcj = vj - cross(wj, nrm) * aj; // v_j + ω_j × (−a_j n)
        const Vec<D> u = vcj - vci;
        const Vec<D> ut = u - u.dot(nrm) * nrm;
        const Vec<D> u_end =
            (vj_end - cross(wj_end, nrm) * aj) - (vi_end + cross(wi_end, nrm) * ai);
        const double hdot = -u_end.dot(nrm);

        // Normal force.
        double fe, fv, ee, kt;
        if constexpr (Law == NormalLaw::linear) {
            fe = contacts.normal_stiffness[c] * h;
            fv = contacts.damping[c] * hdot;
            ee = 0.5 * fe * h;
            kt = contacts.tangential_stiffness[c];
            dissipated += fv * hdot * ctx.elapsed;
        } else {
            const double sh = std::sqrt(h);
            fe = contacts.normal_stiffness[c] * h * sh;
            const double damping = contacts.damping[c] * std::sqrt(sh);
            fv = damping * hdot;
            ee = 0.4 * fe * h;
            kt = contacts.tangential_stiffness[c] * sh;
            dissipated += fv * hdot * ctx.elapsed;
        }
        double fc = 0.0;
        if constexpr (Cohesive) {
            const double sh = std::sqrt(h);
            fc = -contacts.cohesion[c] * sh;
            ee += 2.0 / 3.0 * fc * h;
        }

        // Tangential spring: carried with the pair, incremented, bounded by Coulomb.
        Vec<D> ft = Vec<D>::Zero();
        if (status[c] != ContactStatus::open) {
            const Spin<D> mean_spin = 0.5 * (wi + wj);
            ft = tangential_history::transport<D>(history[c], contacts.normal[c], nrm, mean_spin,
                                                  ctx.dt);
        }
        ft -= kt * ctx.elapsed * ut;
        const Vec<D> trial = ft;
        const bool sliding = coulomb::project<D>(ft, ctx.friction, fe + fc);
        if (kt > 0.0) {
            ee += 0.5 * ft.squaredNorm() / kt;
            if (sliding) {
                // Friction work: the Coulomb force times the plastic slip ‖F_trial − F_T‖/k_t.
                dissipated += ft.norm() * (trial - ft).norm() / kt;
            }
        }

        const Vec<D> f = (fe + fv + fc) * nrm + ft;
        const auto nxft = cross(nrm, ft);
        force -= f;
        torque -= ai * nxft;
        history[c] = ft;
        contacts.normal[c] = nrm;
        status[c] = sliding ? ContactStatus::sliding : ContactStatus::sticking;
        f_out[c] = f;
        if (!wall) {
            contacts.torque_j[c] = -aj * nxft;
        }
        contacts.overlap[c] = h;
        contacts.elastic_energy[c] = ee;
        if (!j_free && i_free) {
            boundary_work -= f.dot(vcj) * ctx.elapsed;
        } else if (j_free && !i_free) {
            boundary_work += f.dot(vci) * ctx.elapsed;
        }
    }
    grains.force[i] = force;
    grains.torque[i] = torque;
    grains.dissipated[i] += dissipated;
    grains.boundary_work[i] += boundary_work;
}

} // namespace grains
