#include "solvers/md/molecular_dynamics.hpp"

#include "core/errors.hpp"
#include "core/initial_overlaps.hpp"
#include "core/observables.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

namespace grains {

namespace {

// Below this many grains, one thread: the loops are too short to pay for a parallel region.
constexpr std::size_t parallel_threshold = 2048;

// How often (in steps) the method reports its progress.
constexpr std::uint64_t progress_interval = 512;

std::string g(double x) {
    char buffer[32];
    std::snprintf(buffer, sizeof buffer, "%.6g", x);
    return buffer;
}

bool finite(double x) {
    return std::isfinite(x);
}
template <int D>
bool finite(const Vec<D>& v) {
    return v.allFinite();
}

} // namespace

template <int D>
MolecularDynamics<D>::MolecularDynamics(const Scene<D>& scene)
    : scene_(scene), model_(make_md_model(scene)),
      network_(scene.grain_count(), scene.wall_count()) {
    if (!scene.md.allow_initial_overlap && scene.grain_count() > 0) {
        const InitialOverlaps overlaps = find_initial_overlaps(scene);
        if (overlaps.count > 0) {
            throw SceneError("md: " + describe_overlaps(scene, overlaps) +
                             "; set [md] allow_initial_overlap = true to accept them");
        }
    }
    const std::size_t n = scene.grain_count();
    grains_.radius.resize(n);
    grains_.inverse_mass.resize(n);
    grains_.inverse_inertia.resize(n);
    for (std::size_t i = 0; i < n; ++i) {
        grains_.radius[i] = 0.5 * scene.grains.diameter[i];
        const bool fixed = scene.grains.fixed[i] != 0;
        grains_.inverse_mass[i] = fixed ? 0.0 : 1.0 / scene.grains.mass[i];
        grains_.inverse_inertia[i] = fixed ? 0.0 : 1.0 / scene.grains.inertia[i];
    }
    grains_.force.assign(n, Vec<D>::Zero());
    grains_.torque.assign(n, zero_spin<D>());
    grains_.reference.assign(n, Vec<D>::Zero());
    grains_.velocity.assign(n, Vec<D>::Zero());
    grains_.spin.assign(n, zero_spin<D>());
    grains_.dissipated.assign(n, 0.0);
    grains_.boundary_work.assign(n, 0.0);
}

template <int D>
std::vector<std::string> MolecularDynamics<D>::series_names() const {
    return {"elastic_energy", "dissipated_energy", "boundary_work",      "energy_balance",
            "contacts",       "sliding_contacts",  "neighbour_rebuilds", "timestep"};
}

template <int D>
void MolecularDynamics<D>::start(State<D>& state) {
    state_ = &state;
    step_ = 0;
    state.time = 0.0;
    rebuild(state);
    grains_.velocity = state.velocity;
    grains_.spin = state.angular_velocity;
    evaluate_forces(state, /*elapsed=*/0.0);
    gather_and_kick(state, /*kick=*/false);
}

template <int D>
void MolecularDynamics<D>::advance(State<D>& state, double until) {
    state_ = &state;
    const double dt = model_.timestep;
    // Steps land on the grid t_k = k Δt; a step that reaches `until` up to round-off is taken.
    while (static_cast<double>(step_ + 1) * dt <= until + 1e-9 * dt) {
        step(state);
        if (step_ % progress_interval == 0) {
            this->report_progress(state.time);
        }
    }
}

template <int D>
void MolecularDynamics<D>::step(State<D>& state) {
    kick_and_drift(state);
    ++step_;
    state.time = static_cast<double>(step_) * model_.timestep;
    double wall_displacement2 = 0.0;
    for (std::size_t w = 0; w < scene_.walls.size(); ++w) {
        state.wall_point[w] = scene_.walls[w].point + scene_.walls[w].velocity * state.time;
        wall_displacement2 =
            std::max(wall_displacement2, (state.wall_point[w] - wall_reference_[w]).squaredNorm());
    }
    const double half_skin2 = 0.25 * model_.skin * model_.skin;
    if (max_displacement2_ > half_skin2 || wall_displacement2 > half_skin2) {
        rebuild(state);
    }
    evaluate_forces(state, model_.timestep);
    gather_and_kick(state, /*kick=*/true);
}

template <int D>
void MolecularDynamics<D>::kick_and_drift(State<D>& state) {
    const double dt = model_.timestep;
    const std::size_t n = state.size();
    double max2 = 0.0;
#pragma omp parallel for schedule(static) reduction(max : max2) if (n >= parallel_threshold)
    for (std::size_t i = 0; i < n; ++i) {
        if (grains_.inverse_mass[i] > 0.0) {
            state.velocity[i] += (0.5 * dt * grains_.inverse_mass[i]) * grains_.force[i];
            state.angular_velocity[i] +=
                (0.5 * dt * grains_.inverse_inertia[i]) * grains_.torque[i];
        }
        // The contacts see v_{k+1/2} + F_k Δt/2m, an O(Δt²) estimate of v_{k+1}.
        grains_.velocity[i] =
            state.velocity[i] + (0.5 * dt * grains_.inverse_mass[i]) * grains_.force[i];
        grains_.spin[i] =
            state.angular_velocity[i] + (0.5 * dt * grains_.inverse_inertia[i]) * grains_.torque[i];
        state.position[i] += dt * state.velocity[i];
        state.orientation[i] = rotated(state.orientation[i], state.angular_velocity[i], dt);
        max2 = std::max(max2, (state.position[i] - grains_.reference[i]).squaredNorm());
    }
    max_displacement2_ = max2;
}

template <int D>
void MolecularDynamics<D>::rebuild(State<D>& state) {
    const std::size_t n = state.size();
    for (std::size_t i = 0; i < n; ++i) {
        scene_.box.wrap(state.position[i], state.image[i]);
    }
    search_.rebuild(scene_.box, state.position, scene_.grains.diameter, model_.skin);
    search_.find_wall_candidates(scene_.walls, state.wall_point, state.position,
                                 scene_.grains.diameter, model_.skin);
    const std::vector<std::uint8_t>& fixed = scene_.grains.fixed;
    contact_keys_from_candidates<D>(
        search_.pairs(), search_.wall_candidates(), std::span<const ImageCount<D>>(state.image),
        scene_.walls.size(), keys_,
        [&fixed](const CandidatePair& p) { return !(fixed[p.i] && fixed[p.j]); },
        [&fixed](const WallCandidate& w) { return !fixed[w.grain]; });
    network_.update(keys_);
    network_.carry(contacts_.normal, Vec<D>(Vec<D>::Zero()));
    set_contact_parameters(state);
    grains_.reference = state.position;
    wall_reference_ = state.wall_point;
    max_displacement2_ = 0.0;
    ++rebuilds_;
}

template <int D>
void MolecularDynamics<D>::set_contact_parameters(const State<D>& state) {
    const std::size_t n = state.size();
    const std::span<const ContactKey> keys = network_.keys();
    const std::size_t m = keys.size();
    MdContacts<D>& c = contacts_;
    c.first.assign(n + 1, 0);
    c.j_first.assign(n + 1, 0);
    for (const ContactKey& k : keys) {
        ++c.first[k.i + 1];
        if (k.j < n) {
            ++c.j_first[k.j + 1];
        }
    }
    for (std::size_t i = 0; i < n; ++i) {
        c.first[i + 1] += c.first[i];
        c.j_first[i + 1] += c.j_first[i];
    }
    c.j_contacts.resize(c.j_first[n]);
    {
        std::vector<std::uint32_t>& cursor = c.body; // reused as scratch before being filled
        cursor.assign(c.j_first.begin(), c.j_first.end() - 1);
        for (std::size_t k = 0; k < m; ++k) {
            if (keys[k].j < n) {
                c.j_contacts[cursor[keys[k].j]++] = static_cast<std::uint32_t>(k);
            }
        }
    }
    c.body.resize(m);
    c.offset.resize(m);
    c.damping.resize(m);
    c.normal_stiffness.resize(m);
    c.tangential_stiffness.resize(m);
    c.cohesion.resize(m);
    c.torque_j.assign(m, zero_spin<D>());
    c.overlap.assign(m, 0.0);
    c.elastic_energy.assign(m, 0.0);

    const MdModel<D>& md = model_;
    const auto& d = scene_.grains.diameter;
    for (std::size_t k = 0; k < m; ++k) {
        const ContactKey& key = keys[k];
        const std::uint32_t i = key.i, j = key.j;
        c.body[k] = j;
        const bool wall = j >= n;
        const double ri = grains_.radius[i];
        double inverse_mass_sum = grains_.inverse_mass[i];
        double r_star, d_star;
        hertz_mindlin::Material other = md.grain_material;
        if (wall) {
            c.offset[k].setZero();
            r_star = ri;
            d_star = 2.0 * d[i];
            if (!md.wall_material.empty()) {
                other = md.wall_material[j - n];
            }
        } else {
            c.offset[k] = scene_.box.offset(contact_shift<D>(key, state.image));
            const double rj = grains_.radius[j];
            inverse_mass_sum += grains_.inverse_mass[j];
            r_star = ri * rj / (ri + rj);
            d_star = 2.0 * d[i] * d[j] / (d[i] + d[j]);
        }
        const double m_star = 1.0 / inverse_mass_sum; // a fixed body has 1/m = 0
        if (md.law == NormalLaw::linear) {
            c.normal_stiffness[k] = md.kn;
            c.tangential_stiffness[k] = md.kt;
            c.damping[k] = md.damping_ratio * 2.0 * std::sqrt(m_star * md.kn);
        } else {
            const hertz_mindlin::PairStiffness s =
                hertz_mindlin::pair_stiffness(md.grain_material, other, r_star);
            c.normal_stiffness[k] = s.normal;
            c.tangential_stiffness[k] = s.tangential;
            c.damping[k] = md.hertz_damping * std::sqrt(m_star * s.normal);
        }
        c.cohesion[k] = md.cohesion * std::sqrt(d_star);
    }
}

template <int D>
void MolecularDynamics<D>::evaluate_forces(const State<D>& state, double elapsed) {
    const std::size_t n = state.size();
    const MdStepContext ctx{model_.timestep, elapsed, model_.friction};
    auto run = [&]<NormalLaw Law, bool Cohesive>() {
#pragma omp parallel for schedule(static) if (n >= parallel_threshold)
        for (std::size_t i = 0; i < n; ++i) {
            contact_forces_of<D, Law, Cohesive>(static_cast<std::uint32_t>(i), scene_, state, ctx,
                                                grains_, contacts_, network_);
        }
    };
    const bool cohesive = model_.cohesion > 0.0;
    if (model_.law == NormalLaw::linear) {
        cohesive ? run.template operator()<NormalLaw::linear, true>()
                 : run.template operator()<NormalLaw::linear, false>();
    } else {
        cohesive ? run.template operator()<NormalLaw::hertz, true>()
                 : run.template operator()<NormalLaw::hertz, false>();
    }
}

template <int D>
void MolecularDynamics<D>::gather_and_kick(State<D>& state, bool kick) {
    const std::size_t n = state.size();
    const double dt = model_.timestep;
    const std::span<const Vec<D>> f = network_.force();
    std::size_t bad = n;
#pragma omp parallel for schedule(static) reduction(min : bad) if (n >= parallel_threshold)
    for (std::size_t i = 0; i < n; ++i) {
        Vec<D> force = grains_.force[i];
        Spin<D> torque = grains_.torque[i];
        for (std::uint32_t k = contacts_.j_first[i]; k < contacts_.j_first[i + 1]; ++k) {
            const std::uint32_t c = contacts_.j_contacts[k];
            force += f[c];
            torque += contacts_.torque_j[c];
        }
        grains_.force[i] = force;
        grains_.torque[i] = torque;
        const double inverse_mass = grains_.inverse_mass[i];
        if (inverse_mass == 0.0) {
            continue;
        }
        // The velocity of the next drift: v_{k+1/2} + F Δt/m inside a step, v_0 + F Δt/2m at
        // the start. More than a diameter per step, or anything not finite, is a divergence.
        const Vec<D> next = state.velocity[i] + (kick ? dt : 0.5 * dt) * inverse_mass * force;
        const double d = 2.0 * grains_.radius[i];
        if (!finite<D>(force) || !finite(squared_norm(torque)) ||
            !((next * dt).squaredNorm() <= d * d)) {
            bad = std::min(bad, i);
        }
        if (kick) {
            state.velocity[i] += (0.5 * dt * inverse_mass) * force;
            state.angular_velocity[i] += (0.5 * dt * grains_.inverse_inertia[i]) * torque;
        }
    }
    if (bad < n) {
        // The kick has been applied (or not, at the start): half a step of F remains either way.
        const Vec<D> next =
            state.velocity[bad] + 0.5 * dt * grains_.inverse_mass[bad] * grains_.force[bad];
        throw RunFailure(
            "md diverged at step " + std::to_string(step_) + " (t = " + g(state.time) +
            "): grain " + std::to_string(bad) +
            (finite<D>(grains_.force[bad])
                 ? " would move by " + g(next.norm() * dt / (2 * grains_.radius[bad])) +
                       " diameters in one step (|F| = " + g(grains_.force[bad].norm()) + ")"
                 : " has a non-finite force") +
            "; the time step may be too large or the grains too soft");
    }
}

template <int D>
void MolecularDynamics<D>::series_values(std::span<double> out) const {
    double elastic = 0.0, dissipated = 0.0, work = 0.0;
    std::size_t touching = 0, sliding = 0;
    const std::span<const ContactStatus> status = network_.status();
    for (std::size_t c = 0; c < status.size(); ++c) {
        elastic += contacts_.elastic_energy[c];
        touching += status[c] != ContactStatus::open;
        sliding += status[c] == ContactStatus::sliding;
    }
    for (std::size_t i = 0; i < grains_.dissipated.size(); ++i) {
        dissipated += grains_.dissipated[i];
        work += grains_.boundary_work[i];
    }
    double mechanical = 0.0;
    if (state_ != nullptr) {
        std::vector<double> common(common_series_names<D>().size());
        common_series_values<D>(scene_, *state_, common);
        mechanical = common[0] + common[3]; // kinetic + gravitational
    }
    out[0] = elastic;
    out[1] = dissipated;
    out[2] = work;
    out[3] = mechanical + elastic + dissipated - work;
    out[4] = static_cast<double>(touching);
    out[5] = static_cast<double>(sliding);
    out[6] = static_cast<double>(rebuilds_);
    out[7] = model_.timestep;
}

template <int D>
void MolecularDynamics<D>::contacts(const State<D>& state, FrameContacts<D>& out) const {
    out.clear();
    const std::span<const ContactKey> keys = network_.keys();
    const std::span<const ContactStatus> status = network_.status();
    const std::span<const Vec<D>> force = network_.force();
    for (std::size_t c = 0; c < keys.size(); ++c) {
        if (status[c] == ContactStatus::open) {
            continue;
        }
        out.i.push_back(keys[c].i);
        out.j.push_back(keys[c].j);
        const ImageCount<D> s = contact_shift<D>(keys[c], state.image);
        std::array<std::int32_t, D> shift{};
        for (int a = 0; a < D; ++a) {
            shift[a] = s[a];
        }
        out.shift.push_back(shift);
        out.normal.push_back(contacts_.normal[c]);
        out.force.push_back(force[c]);
        out.gap.push_back(-contacts_.overlap[c]);
        out.status.push_back(static_cast<std::uint8_t>(status[c]));
    }
}

template class MolecularDynamics<2>;
template class MolecularDynamics<3>;

} // namespace grains
