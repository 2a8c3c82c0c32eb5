#pragma once
// The contact forces of one md step (docs/theory/md.md).
//
// For a contact c between grain i and body j (a grain, or a wall), at overlap h > 0:
//   geometry   ℓ = x_j + offset_c − x_i, n = ℓ/|ℓ|, h = R_i + R_j − |ℓ|        (grain j)
//              n = −n_w, h = R_i − (x_i − p_w)·n_w                               (wall w)
//   lever arms a_i = R_i − h/2, a_j = R_j − h/2 (the contact point is mid-overlap)
//   velocity   u = v_j − v_i − (a_j ω_j + a_i ω_i) × n   of j relative to i at the contact point
//              (two of them: the half-step velocities move the spring, the end-of-step
//              estimates drive the dashpot, see MdBody), ḣ = −u·n, u_t = u − (u·n) n
//   normal     linear: F_N^e = k_n h,          F_N^v = α_c ḣ_w         (α_c = ζ 2√(m* k_n))
//              Hertz:  F_N^e = k_c h^{3/2},     F_N^v = α_c h^{1/4} ḣ   (α_c = c √(m* k_c))
//              cohesion (2D): F^C = −γ √(d* h)   (conservative: part of the elastic force)
//   tangential F_T ← transport(F_T) − k_t u_t Δt, k_t = K_T (linear) or k_t,c √h (Mindlin),
//              then projected on ‖F_T‖ ≤ μ max(F_N^e + F^C, 0)   (elastic parts only)
//   force      f = (F_N^e + F_N^v + F^C) n + F_T, exerted by i on j; torques
//              τ_i = −a_i n × F_T,  τ_j = −a_j n × F_T.
// The contact lasts while h > 0 (the force may be slightly attractive at its end): the
// closed forms of laws/linear_dashpot.hpp and the mapping of laws/hertz_damping.hpp are for that
// convention. ḣ_w is the linear dashpot's rate over the sample's kick window
// (linear_dashpot::dashpot_rate): ḣ inside a contact; at its first and last samples the change of
// h⁺ across the part of the window in contact, over Δt, so that the dashpot's impulse does not
// depend on where the contact starts and ends between steps (else a first-order error of e_N).
// It needs the pair's 1/m* and where the previous sample stood (MdContacts); the second sample
// of a contact takes ḣ from its half-step velocity and its own acceleration, the end-of-step
// estimate being spoilt by the first sample's window force. The Hertz dashpot vanishes with
// h^{1/4} at both ends and is sampled as it is (docs/theory/linear-dashpot.md, measured there).
//
// Energies. Dissipation: α ḣ² Δt (viscous, with the Hertz factor h^{1/4}; at the linear dashpot's
// end samples α ḣ_w ḣ_mid Δt, ḣ_mid the rate at the middle of the kick, from the half-step rate
// and the contact's own normal force: the window force changes ḣ by up to 2ζω₀Δt) and, when the
// Coulomb projection acts, the friction work ‖F_T‖ times the plastic slip ‖F_T^trial − F_T‖/k_t.
// Work of the boundary (walls, fixed grains and the grains of bodies: what moves them is not
// these contacts): −f·v_j^c Δt for a contact
// of a free grain i with a boundary body j (f·v_i^c Δt when the boundary body is i). Each contact
// adds them to grain i's accumulators, so the totals are sums in a fixed order whatever the
// threads. The elastic energy is a function of the configuration, computed at output instants
// (contact_geometry below).
//
// Order. The loop runs over grains i, each over its contacts in key order (grains j, then walls);
// grain i's own sums are kept in registers and written once; what goes to j (f_c, τ_j,c) is
// stored per contact and gathered by j afterwards (j is flagged, loaded_as_second). No two
// threads write the same memory (but for that flag, where they write the same value), and every
// sum has the same order for any thread count. A pair that was open and stays open writes
// nothing (most candidates of a Verlet list are such pairs).
#include "core/contact_geometry_stage.hpp"
#include "core/contact_network.hpp"
#include "core/scene.hpp"
#include "core/verlet_list.hpp"
#include "laws/coulomb.hpp"
#include "laws/linear_dashpot.hpp"
#include "laws/tangential_history.hpp"

#include <array>
#include <atomic>
#include <cmath>
#include <cstdint>
#include <vector>

namespace grains {

// What the contact loop reads of a grain, in two hot arrays (Box2D's b2BodyState, split once
// more by what each candidate pair needs):
//   MdSphere  x, radius: all that the overlap test of a candidate pair reads — 32 bytes in 3D,
//             so that the positions of 3·10⁴ grains stay in a 1 MB cache while the Verlet
//             list's mostly open candidates are tested;
//   MdBody    the velocities, read only by touching pairs and by the integrator:
//     v, w    velocity and spin of the half step, v_{k−1/2}: (x_k − x_{k−1})/Δt
//     v_end,  the estimate v_{k−1/2} + F_{k−1} Δt/2m of the velocity at t_k (O(Δt²)), w_end alike
template <int D>
struct MdSphere {
    Vec<D> x;
    double radius;
};

template <int D>
struct MdBody {
    Vec<D> v;
    Vec<D> v_end;
    Spin<D> w;
    Spin<D> w_end;
};

// Per-grain arrays of md other than the hot ones (n entries each).
template <int D>
struct MdGrains {
    std::vector<MdSphere<D>> sphere;
    std::vector<MdBody<D>> body;
    std::vector<double> inverse_mass;    // 0 for fixed grains
    std::vector<double> inverse_inertia; // 0 for fixed grains
    std::vector<Vec<D>> force;           // contact force on i of its own contacts (gravity apart)
    std::vector<Spin<D>> torque;         // torque on i of its own contacts
    std::vector<double> dissipated;      // energy dissipated by grain i's contacts, cumulated
    std::vector<double> boundary_work;   // work of the boundary on grain i's contacts, cumulated
    std::vector<std::uint64_t> orientation_step; // the step its orientation is integrated to
    // 1 when grain i is the second body of a touching contact of the last evaluation: only then
    // has it contact shares to gather (most grains of a gas have none). Set by the contact loop
    // through atomic_ref: several threads may store the same 1, in any order, with one result.
    std::vector<std::uint8_t> loaded_as_second;
};

// Per-contact arrays of md, in the order of the Verlet list (core/verlet_list.hpp), which also
// holds the indices (first, body, shift…).
template <int D>
struct MdContacts {
    std::vector<double> damping;              // (m) α_c
    std::vector<double> normal_stiffness;     // (m) Hertz k_c (unused by the linear law)
    std::vector<double> tangential_stiffness; // (m) Mindlin k_t,c (unused by the linear law)
    std::vector<double> cohesion;             // (m) γ √d* (empty without cohesion)
    std::vector<Spin<D>> torque_j;            // (m) τ_j of the last evaluation
    std::vector<double> overlap;              // (m) h of the last evaluation, carried (Hertz only)
    std::vector<double> inverse_reduced_mass; // (m) 1/m* (linear law only)
    std::vector<std::uint8_t> dashpot_phase;  // (m) linear_dashpot::DashpotPhase, carried (linear)
};

struct MdStepContext {
    double dt = 0.0;      // the time step (for the tangential transport)
    double elapsed = 0.0; // time since the previous evaluation: Δt, or 0 at the start
    double friction = 0.0;
    double kn = 0.0; // linear law
    double kt = 0.0; // linear law
};

// The arrays one evaluation reads and writes, as plain pointers taken once per block of grains:
// the loops below store bytes (statuses, flags), which may alias anything, and through the
// containers every such store would force the compiler to reload every container's address.
template <int D>
struct MdLoopArrays {
    std::size_t n;
    const std::uint32_t* first;
    const std::uint32_t* body;
    const std::uint8_t* shift;
    const Vec<D>* offset;
    const MdSphere<D>* sphere;
    const MdBody<D>* bodies;
    const double* inverse_mass;
    Vec<D>* force_i;
    Spin<D>* torque_i;
    double* dissipated;
    double* boundary_work;
    std::uint8_t* loaded_as_second;
    Vec<D>* f_out;
    Vec<D>* history;
    ContactStatus* status;
    Vec<D>* normal; // the network's: n of the last evaluation, carried
    double* gap;    // the network's: g = −h of the last evaluation of a touching contact
    Spin<D>* torque_j;
    const double* damping;
    const double* normal_stiffness;
    const double* tangential_stiffness;
    double* overlap;
    const double* cohesion;
    const double* inverse_reduced_mass;
    std::uint8_t* dashpot_phase;
    const Wall<D>* walls;
    const Vec<D>* wall_point;
    const Vec<D>* wall_velocity; // over the step being taken
    const Vec<D>* velocity_jump; // of a periodic image, by shift code (core/cell.hpp)

    MdLoopArrays(const Scene<D>& scene, const State<D>& state, MdGrains<D>& grains,
                 MdContacts<D>& contacts, VerletList<D>& list, const std::vector<Vec<D>>& wall_v)
        : n(grains.body.size()), first(list.first.data()), body(list.body.data()),
          shift(list.shift.data()), offset(list.offset.data()), sphere(grains.sphere.data()),
          bodies(grains.body.data()), inverse_mass(grains.inverse_mass.data()),
          force_i(grains.force.data()), torque_i(grains.torque.data()),
          dissipated(grains.dissipated.data()), boundary_work(grains.boundary_work.data()),
          loaded_as_second(grains.loaded_as_second.data()), f_out(list.network().force().data()),
          history(list.network().tangential_history().data()),
          status(list.network().status().data()), normal(list.network().normal().data()),
          gap(list.network().gap().data()), torque_j(contacts.torque_j.data()),
          damping(contacts.damping.data()), normal_stiffness(contacts.normal_stiffness.data()),
          tangential_stiffness(contacts.tangential_stiffness.data()),
          overlap(contacts.overlap.data()), cohesion(contacts.cohesion.data()),
          inverse_reduced_mass(contacts.inverse_reduced_mass.data()),
          dashpot_phase(contacts.dashpot_phase.data()), walls(scene.walls.data()),
          wall_point(state.wall_point.data()), wall_velocity(wall_v.data()),
          velocity_jump(list.velocity_jump.data()) {}
};

// What a touching contact adds to its first grain i.
template <int D>
struct MdGrainSums {
    Vec<D> force = Vec<D>::Zero();
    Spin<D> torque = zero_spin<D>();
    double dissipated = 0.0;
    double boundary_work = 0.0;
};

// Force of touching contact c between grain i (sphere si, body bi) and body j, at unit normal
// nrm (from i towards j) and overlap h > 0; `motion` is j's velocity when j is a wall, and the
// velocity jump of j's periodic image when j is a grain (zero in a cell at rest).
template <int D, NormalLaw Law, bool Cohesive>
inline void touching_contact(std::uint32_t c, std::uint32_t i, std::uint32_t j, bool wall,
                             const Vec<D>& nrm, double h, const Vec<D>& motion,
                             const MdStepContext& ctx, const MdLoopArrays<D>& a,
                             MdGrainSums<D>& sums) {
    const MdSphere<D>& si = a.sphere[i];
    const MdBody<D>& bi = a.bodies[i];
    Vec<D> vj, vj_end;
    Spin<D> wj, wj_end;
    double aj = 0.0;
    if (!wall) {
        const MdBody<D>& bj = a.bodies[j];
        vj = bj.v + motion;
        vj_end = bj.v_end + motion;
        wj = bj.w;
        wj_end = bj.w_end;
        aj = a.sphere[j].radius - 0.5 * h;
    } else {
        vj = vj_end = motion;
        wj = wj_end = zero_spin<D>();
    }
    const double ai = si.radius - 0.5 * h;
    const Vec<D> vci = surface_point_velocity<D>(bi.v, bi.w, nrm, ai); // v_i + ω_i × (a_i n)
    const Vec<D> vcj = surface_point_velocity<D>(vj, wj, nrm, -aj);    // v_j + ω_j × (−a_j n)
    const Vec<D> u = vcj - vci;
    const Vec<D> ut = u - u.dot(nrm) * nrm;
    const Vec<D> u_end = surface_point_velocity<D>(vj_end, wj_end, nrm, -aj) -
                         surface_point_velocity<D>(bi.v_end, bi.w_end, nrm, ai);
    double hdot = -u_end.dot(nrm);
    const bool was_open = a.status[c] == ContactStatus::open;

    // Normal force.
    double fe, kt;
    if constexpr (Law == NormalLaw::linear) {
        fe = ctx.kn * h;
        kt = ctx.kt;
    } else {
        const double sh = std::sqrt(h);
        fe = a.normal_stiffness[c] * h * sh;
        // Mindlin k_t ∝ √h at the mid-step overlap, (h_k + h_{k+1})/2 (h_k = 0 for a new
        // contact): with the end-of-step overlap the sticking branch is first order in Δt
        // (the spin of Chung & Ooi's test 5 was 4 % low at τ_c/200; 0.4 % at mid-step).
        const double h_before = was_open ? 0.0 : a.overlap[c];
        kt = a.tangential_stiffness[c] * std::sqrt(0.5 * (h + h_before));
        a.overlap[c] = h;
    }
    double fc = 0.0;
    if constexpr (Cohesive) {
        fc = -a.cohesion[c] * std::sqrt(h);
    }
    double damping = a.damping[c];
    double fv;
    if constexpr (Law == NormalLaw::hertz) {
        damping *= std::sqrt(std::sqrt(h));
        fv = damping * hdot;
        sums.dissipated += fv * hdot * ctx.elapsed;
    } else {
        fv = 0.0;
        if (damping > 0.0) {
            using linear_dashpot::DashpotPhase;
            const auto previous = static_cast<DashpotPhase>(a.dashpot_phase[c]);
            const double inverse_m = a.inverse_reduced_mass[c];
            const double hdot_half = -u.dot(nrm);
            if (!was_open && previous == DashpotPhase::started) {
                hdot = linear_dashpot::second_sample_rate(h, hdot_half, ctx.kn, damping, inverse_m,
                                                          ctx.dt);
            }
            const linear_dashpot::DashpotRate w = linear_dashpot::dashpot_rate(
                h, hdot, ctx.kn, damping, inverse_m, ctx.dt, previous, was_open);
            fv = damping * w.rate;
            if (w.inside) {
                sums.dissipated += fv * hdot * ctx.elapsed;
            } else {
                const double hdot_mid = hdot_half - 0.5 * ctx.dt * inverse_m * (fe + fv + fc);
                sums.dissipated += fv * hdot_mid * ctx.elapsed;
            }
            if (w.phase != previous) {
                a.dashpot_phase[c] = static_cast<std::uint8_t>(w.phase);
            }
        }
    }

    // Tangential spring: carried with the pair, incremented, bounded by Coulomb.
    Vec<D> ft = Vec<D>::Zero();
    if (!was_open) {
        const Spin<D> mean_spin = 0.5 * (bi.w + wj);
        ft = tangential_history::transport<D>(a.history[c], a.normal[c], nrm, mean_spin, ctx.dt);
    }
    ft -= kt * ctx.elapsed * ut;
    const Vec<D> trial = ft;
    const bool sliding = coulomb::project<D>(ft, ctx.friction, fe + fc);
    if (sliding && kt > 0.0) {
        // Friction work: the Coulomb force times the plastic slip ‖F_trial − F_T‖/k_t.
        sums.dissipated += ft.norm() * (trial - ft).norm() / kt;
    }

    const Vec<D> f = (fe + fv + fc) * nrm + ft;
    const auto nxft = cross(nrm, ft);
    sums.force -= f;
    sums.torque -= ai * nxft;
    a.history[c] = ft;
    a.normal[c] = nrm;
    a.gap[c] = -h;
    a.status[c] = sliding ? ContactStatus::sliding : ContactStatus::sticking;
    a.f_out[c] = f;
    if (!wall) {
        a.torque_j[c] = -aj * nxft;
        std::atomic_ref<std::uint8_t>(a.loaded_as_second[j]).store(1, std::memory_order_relaxed);
    }
    const bool i_free = a.inverse_mass[i] > 0.0;
    const bool j_free = !wall && a.inverse_mass[j] > 0.0;
    // The image of a moving cell moves at v_j + jump: between free grains the cell does the
    // work −f·jump; with a boundary body, the body's image is what moves (docs/theory/
    // boundaries.md, "Energy").
    if (!j_free && i_free) {
        sums.boundary_work -= f.dot(vcj) * ctx.elapsed;
    } else if (j_free && !i_free) {
        sums.boundary_work += f.dot(vci - motion) * ctx.elapsed;
    } else if (j_free && i_free && !wall) {
        sums.boundary_work -= f.dot(motion) * ctx.elapsed;
    }
}

// Forces of the contacts of grain i; writes force[i], torque[i] (i's share) and the per-contact
// data. Most candidates are open pairs: their path is the overlap test alone. Inlined into the
// loops that call it (GCC's heuristics left it a call per grain, with ≈ 2 candidates a grain in a
// gas); touching_contact above is not: it is the rare path there.
template <int D, NormalLaw Law, bool Cohesive>
[[gnu::always_inline]] inline void contact_forces_of(std::uint32_t i, const MdStepContext& ctx,
                                                     const MdLoopArrays<D>& a) {
    const MdSphere<D> si = a.sphere[i];
    MdGrainSums<D> sums;
    for (std::uint32_t c = a.first[i]; c < a.first[i + 1]; ++c) {
        const std::uint32_t j = a.body[c];
        if (j < a.n) {
            const MdSphere<D>& sj = a.sphere[j];
            const Vec<D> l = sj.x + a.offset[a.shift[c]] - si.x;
            const double reach = si.radius + sj.radius;
            const double l2 = l.squaredNorm();
            if (l2 >= reach * reach) {
                if (a.status[c] != ContactStatus::open) {
                    a.status[c] = ContactStatus::open;
                    a.f_out[c].setZero();
                    a.torque_j[c] = zero_spin<D>();
                }
                continue;
            }
            const ContactGeometry<D> geometry = grain_pair_geometry<D>(l, l2, reach);
            touching_contact<D, Law, Cohesive>(c, i, j, false, geometry.normal, -geometry.gap,
                                               a.velocity_jump[a.shift[c]], ctx, a, sums);
        } else {
            const ContactGeometry<D> geometry = grain_wall_geometry<D>(
                si.x, si.radius, a.wall_point[j - a.n], a.walls[j - a.n].normal);
            if (geometry.gap >= 0.0) {
                if (a.status[c] != ContactStatus::open) {
                    a.status[c] = ContactStatus::open;
                    a.f_out[c].setZero();
                }
                continue;
            }
            touching_contact<D, Law, Cohesive>(c, i, j, true, geometry.normal, -geometry.gap,
                                               a.wall_velocity[j - a.n], ctx, a, sums);
        }
    }
    a.force_i[i] = sums.force;
    a.torque_i[i] = sums.torque;
    if (sums.dissipated != 0.0) {
        a.dissipated[i] += sums.dissipated;
    }
    if (sums.boundary_work != 0.0) {
        a.boundary_work[i] += sums.boundary_work;
    }
}

// The same for grains begin … end−1.
template <int D, NormalLaw Law, bool Cohesive>
inline void contact_forces(std::uint32_t begin, std::uint32_t end, const MdStepContext& ctx,
                           const MdLoopArrays<D>& a) {
    for (std::uint32_t i = begin; i < end; ++i) {
        contact_forces_of<D, Law, Cohesive>(i, ctx, a);
    }
}

} // namespace grains
