// What contact dynamics reports (solvers/cd/contact_dynamics.hpp): its series, the energies of
// each step (docs/theory/cd.md, "Energy balance"), the frame's contacts as interval means with
// the last step's forces, its warnings and the FCLib dump of a step's problem. The stepping is
// in contact_dynamics.cpp.
#include "solvers/cd/contact_dynamics.hpp"

#include "core/number_text.hpp"
#include "core/observables.hpp"
#include "solvers/cd/problem_export.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>

namespace grains {

template <int D>
void ContactDynamics<D>::series_values(std::span<double> out) const {
    std::size_t active = 0, sticking = 0, sliding = 0;
    for (std::size_t k = 0; k < candidate_.size(); ++k) {
        ++active;
        const Vec<D>& r = r_[k];
        if (r[0] > 0.0) {
            const double bound = problem_.mu[k] * r[0];
            (r.template tail<D - 1>().norm() >= bound * (1.0 - 1e-9) ? sliding : sticking)++;
        }
    }
    out[0] = static_cast<double>(active);
    out[1] = static_cast<double>(sticking);
    out[2] = static_cast<double>(sliding);
    out[3] = static_cast<double>(interval_iterations_);
    out[4] = static_cast<double>(interval_max_iterations_);
    out[5] = interval_worst_residual_;
    out[6] = static_cast<double>(interval_unconverged_);
    out[7] = static_cast<double>(list_.rebuilds());
    out[8] = dt_;
    out[9] = dissipated_ + numerical_dissipation_;
    out[10] = boundary_work_;
    out[11] = mechanical_ + dissipated_ + numerical_dissipation_ - boundary_work_;
    out[12] = numerical_dissipation_;
}

template <int D>
void ContactDynamics<D>::set_mechanical_energy(const State<D>& state) {
    std::vector<double> common(common_series_names<D>().size());
    common_series_values<D>(scene_, state, common);
    mechanical_ = common[0] + common[3]; // kinetic + gravitational
}

template <int D>
void ContactDynamics<D>::step_energies(const State<D>& state) {
    // Over the step (docs/theory/cd.md, "Energy balance"), with ū = (u_k + u_{k+1})/2 the mean
    // of the end velocities at a contact point, a free grain gains exactly
    // ΔK = (m g Δt + Σ P)·v̄ (+ the moments' Σ (a × P)·ω̄), its position moves by Δt v_θ: so
    // ΔK + ΔE_g = Σ_c P·(ū_j − ū_i over its free ends) − (θ − ½) Δt m g·Δv. Per contact, P the
    // impulse exerted by i on j (cohesive percussions included): dissipated −P·(ū_j + J − ū_i);
    // work of the boundary on the free grains P·ū_i (i not free) − P·ū_j (j not free) − P·J,
    // J the velocity jump of j's image. A contact between two boundary bodies enters neither.
    constexpr std::uint32_t no_body = cd::BodyProblem<D>::no_body;
    const std::size_t n = state.size();
    const cd::BodyProblem<D>& p = problem_;
    const std::span<const ContactKey> keys = list_.network().keys();
    // The mean velocity of a contact's end over the step, and whether it is a free grain.
    auto end = [&](std::uint32_t grain, std::uint32_t node, const Vec<D>& arm, bool& free) {
        free = false;
        if (node == no_body) {
            return Vec<D>(p.v_free[grain]); // a body of imposed motion: its mean velocity
        }
        if (node >= n) {
            return Vec<D>(0.5 * (slot_velocity_[node - n] + p.v[node]));
        }
        free = !scene_.boundary_grain(grain);
        return Vec<D>(0.5 * (state.velocity[grain] + cross(state.angular_velocity[grain], arm) +
                             p.v[grain] + cross(p.w[grain], arm)));
    };
    Vec<D> P;
    double dissipated = 0.0, work = 0.0;
    for (std::size_t c = 0; c < active_.size(); ++c) {
        if (!contact_percussion(c, P)) {
            continue;
        }
        const std::uint32_t i = keys[c].i, j = list_.body[c];
        const Vec<D>& normal = list_.network().normal()[c];
        bool free_i = false, free_j = false;
        const Vec<D> vi =
            end(i, node_[i], Vec<D>(0.5 * scene_.grains.diameter[i] * normal), free_i);
        Vec<D> vj, jump = Vec<D>::Zero();
        if (j >= n) {
            const std::uint32_t b = wall_node_[j - n];
            vj = b == no_body ? scene_.walls[j - n].velocity
                              : Vec<D>(0.5 * (slot_velocity_[b - n] + p.v[b]));
        } else {
            vj = end(j, node_[j], Vec<D>(-0.5 * scene_.grains.diameter[j] * normal), free_j);
        }
        if (!free_i && !free_j) {
            continue;
        }
        if (list_.moving_cell) {
            jump = list_.velocity_jump[list_.shift[c]];
        }
        dissipated -= P.dot(vj + jump - vi);
        work += (free_i ? 0.0 : P.dot(vi)) - (free_j ? 0.0 : P.dot(vj)) - P.dot(jump);
    }
    // The θ-scheme moves a grain by Δt v_θ where its kinetic energy changes with v̄: gravity's
    // work differs from the change of E_g by (θ − ½) Δt m g·Δv.
    double numerical = 0.0;
    if (theta_ != 0.5 && scene_.gravity.squaredNorm() > 0.0) {
        for (std::size_t i = 0; i < n; ++i) {
            if (!scene_.boundary_grain(i) && p.inverse_mass[i] > 0.0) {
                numerical += scene_.grains.mass[i] * scene_.gravity.dot(p.v[i] - state.velocity[i]);
            }
        }
        numerical *= (theta_ - 0.5) * dt_;
    }
    dissipated_ += dissipated;
    boundary_work_ += work;
    numerical_dissipation_ += numerical;
}

template <int D>
void ContactDynamics<D>::contacts(const State<D>& state, FrameContacts<D>& out) const {
    // The contacts that took part in a step of the interval (active in its problem, or
    // cohesive), each with its impulse divided by
    // the time stepped, the normal and gap of its last step in the list, and the status of that
    // mean force (sliding on the Coulomb cone, sticking inside it, open if not compressive):
    // the candidates in key order, merged with the departed ones (sorted by key, a key departed
    // more than once adding up), a key both departed and present again being one contact.
    // With each, the force of the last step (contact_force; zero for a departed contact), from
    // which the measurements take the network at the instant (docs/theory/measurements.md).
    out.clear();
    out.interval_mean = true;
    if (!(interval_time_ > 0.0)) {
        return;
    }
    const double scale = 1.0 / interval_time_;
    auto emit = [&](const ContactKey& key, const Vec<D>& impulse, const Vec<D>& normal, double gap,
                    const Vec<D>& last) {
        out.last_step_force.push_back(last);
        append_contact_identity(out, key, state);
        out.normal.push_back(normal);
        const Vec<D> force = scale * impulse;
        out.force.push_back(force);
        out.gap.push_back(gap);
        const double fn = force.dot(normal);
        std::uint8_t status = 0;
        if (fn > 0.0) {
            const double ft = (force - fn * normal).norm();
            status = ft >= scene_.law.friction * fn * (1 - 1e-9) ? 2 : 1;
        }
        out.status.push_back(status);
    };
    std::vector<std::uint32_t> order(departed_key_.size());
    std::iota(order.begin(), order.end(), std::uint32_t{0});
    std::stable_sort(order.begin(), order.end(), [&](std::uint32_t a, std::uint32_t b) {
        return departed_key_[a] < departed_key_[b];
    });
    const std::span<const ContactKey> keys = list_.network().keys();
    std::size_t q = 0;
    // The departed records of one key below `bound` (or all of them), summed; the normal and gap
    // of the last departure.
    auto departed_below = [&](const ContactKey* bound) {
        while (q < order.size() && (bound == nullptr || departed_key_[order[q]] < *bound)) {
            const ContactKey& key = departed_key_[order[q]];
            Vec<D> impulse = Vec<D>::Zero();
            std::uint32_t last = order[q];
            for (; q < order.size() && departed_key_[order[q]] == key; ++q) {
                impulse += departed_impulse_[order[q]];
                last = order[q];
            }
            emit(key, impulse, departed_normal_[last], departed_gap_[last], Vec<D>::Zero());
        }
    };
    for (std::size_t c = 0; c < keys.size(); ++c) {
        departed_below(&keys[c]);
        Vec<D> impulse = impulse_[c];
        bool engaged = engaged_[c] != 0;
        for (; q < order.size() && departed_key_[order[q]] == keys[c]; ++q) {
            impulse += departed_impulse_[order[q]];
            engaged = true;
        }
        if (engaged) {
            Vec<D> last = Vec<D>::Zero();
            if (!contact_force(c, last)) {
                last.setZero();
            }
            emit(keys[c], impulse, list_.network().normal()[c], list_.network().gap()[c], last);
        }
    }
    departed_below(nullptr);
}

template <int D>
std::vector<std::string> ContactDynamics<D>::warnings() const {
    std::vector<std::string> out;
    if (!timestep_notice_.empty()) {
        out.push_back(timestep_notice_);
    }
    if (unconverged_steps_ == 0) {
        return out;
    }
    out.push_back("cd: " + std::to_string(unconverged_steps_) + " of " + std::to_string(step_) +
                  " steps stopped at max_iterations = " + std::to_string(settings_.max_iterations) +
                  " above the tolerance " + six_digits(settings_.tolerance) + " (worst residual " +
                  six_digits(worst_residual_) +
                  "); set [cd] fail_on_max_iterations = true to stop instead");
    return out;
}

template <int D>
void ContactDynamics<D>::dump_fclib() const {
    cd::export_fclib<D>(problem_, scene_.cd.fclib_dump,
                        "grains cd step " + std::to_string(step_) + " of " + scene_.source_name);
}

// The class is instantiated in contact_dynamics.cpp; these are its members defined here.
template void ContactDynamics<2>::series_values(std::span<double>) const;
template void ContactDynamics<2>::contacts(const State<2>&, FrameContacts<2>&) const;
template std::vector<std::string> ContactDynamics<2>::warnings() const;
template void ContactDynamics<2>::step_energies(const State<2>&);
template void ContactDynamics<2>::set_mechanical_energy(const State<2>&);
template void ContactDynamics<2>::dump_fclib() const;
template void ContactDynamics<3>::series_values(std::span<double>) const;
template void ContactDynamics<3>::contacts(const State<3>&, FrameContacts<3>&) const;
template std::vector<std::string> ContactDynamics<3>::warnings() const;
template void ContactDynamics<3>::step_energies(const State<3>&);
template void ContactDynamics<3>::set_mechanical_energy(const State<3>&);
template void ContactDynamics<3>::dump_fclib() const;

} // namespace grains
