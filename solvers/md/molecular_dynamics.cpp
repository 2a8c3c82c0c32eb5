#include "solvers/md/molecular_dynamics.hpp"

#include "core/errors.hpp"
#include "core/initial_overlaps.hpp"
#include "core/number_text.hpp"
#include "core/observables.hpp"
#include "core/step_grid.hpp"

#include <omp.h>

#include <algorithm>
#include <cmath>
#include <limits>

namespace grains {

namespace {

// Below this many grains, one thread: the loops are too short to pay for a parallel region.
constexpr std::size_t parallel_threshold = 2048;

template <int D>
bool finite(const Vec<D>& v) {
    return v.allFinite();
}
bool finite_spin(double w) {
    return std::isfinite(w);
}
bool finite_spin(const Vec<3>& w) {
    return w.allFinite();
}

} // namespace

template <int D>
MolecularDynamics<D>::MolecularDynamics(const Scene<D>& scene)
    : scene_(scene), model_(make_md_model(scene)), list_(scene, model_.skin), boundary_(scene) {
    if (!scene.md.allow_initial_overlap && scene.grain_count() > 0) {
        const InitialOverlaps overlaps = find_initial_overlaps(scene);
        if (overlaps.count > 0) {
            throw SceneError("md: " + describe_overlaps(scene, overlaps) +
                             "; set [md] allow_initial_overlap = true to accept them");
        }
    }
    const std::size_t n = scene.grain_count();
    grains_.sphere.resize(n);
    grains_.body.resize(n);
    grains_.inverse_mass.resize(n);
    grains_.inverse_inertia.resize(n);
    for (std::size_t i = 0; i < n; ++i) {
        grains_.sphere[i].radius = 0.5 * scene.grains.diameter[i];
        const bool fixed = scene.boundary_grain(i);
        grains_.inverse_mass[i] = fixed ? 0.0 : 1.0 / scene.grains.mass[i];
        grains_.inverse_inertia[i] = fixed ? 0.0 : 1.0 / scene.grains.inertia[i];
    }
    grains_.force.assign(n, Vec<D>::Zero());
    grains_.torque.assign(n, zero_spin<D>());
    grains_.dissipated.assign(n, 0.0);
    grains_.boundary_work.assign(n, 0.0);
    grains_.loaded_as_second.assign(n, 0);
    // A load-controlled wall or body moves with the load of the whole evaluation, and a stress
    // axis of the cell with the stress of it, which the fused pass has only at its end.
    fused_ = (n < parallel_threshold || omp_get_max_threads() == 1) &&
             !boundary_.any_load_control() && !scene.cell.any_stress_axis();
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
    boundary_.start(state);
    wall_v_ = state.wall_velocity;
    body_v_ = body_v_end_ = state.body_velocity;
    for (std::size_t i = 0; i < state.size(); ++i) {
        MdBody<D>& b = grains_.body[i];
        grains_.sphere[i].x = state.position[i];
        b.v = b.v_end = state.velocity[i];
        b.w = b.w_end = state.angular_velocity[i];
    }
    grains_.orientation_step.assign(state.size(), 0);
    timestep_ = model_.timestep;
    previous_half_ = 0.0;
    rebuild(state);
    evaluate_forces(state, /*elapsed=*/0.0);
    synchronise(state);
}

template <int D>
void MolecularDynamics<D>::history(const State<D>& state, MethodHistory& out) const {
    (void)state; // the frame's positions are the grains' (synchronise)
    out.clear();
    out.method = name();
    list_.save(out);
    const ContactNetwork<D>& network = list_.network();
    const std::size_t m = network.size();
    std::vector<double> status(m);
    for (std::size_t c = 0; c < m; ++c) {
        status[c] = static_cast<double>(network.status()[c]);
    }
    out.put<Vec<D>>("contact_force", network.force());
    out.put<Vec<D>>("contact_spring", network.tangential_history());
    out.put("contact_status", status);
    out.put<Vec<D>>("contact_normal", network.normal());
    out.put("contact_torque_j", contacts_.torque_j);
    if (model_.law == NormalLaw::hertz) {
        out.put("contact_overlap", contacts_.overlap);
    } else {
        out.put("contact_dashpot_phase", contacts_.dashpot_phase);
    }
    const std::size_t n = grains_.body.size();
    std::vector<Vec<D>> v(n), v_end(n);
    std::vector<Spin<D>> w(n), w_end(n);
    for (std::size_t i = 0; i < n; ++i) {
        v[i] = grains_.body[i].v;
        v_end[i] = grains_.body[i].v_end;
        w[i] = grains_.body[i].w;
        w_end[i] = grains_.body[i].w_end;
    }
    out.put("grain_velocity_half", v);
    out.put("grain_velocity_end", v_end);
    out.put("grain_spin_half", w);
    out.put("grain_spin_end", w_end);
    out.put("grain_force", grains_.force);
    out.put("grain_torque", grains_.torque);
    out.put("grain_dissipated", grains_.dissipated);
    out.put("grain_boundary_work", grains_.boundary_work);
    out.put("grain_loaded_as_second", grains_.loaded_as_second);
    out.put("wall_velocity_half", wall_v_);
    out.put("body_velocity_half", body_v_);
    out.put("body_velocity_end", body_v_end_);
    out.put_scalar<double>("step", static_cast<double>(step_));
    out.put_scalar("timestep", timestep_);
    out.put_scalar("previous_half", previous_half_);
    out.put_scalar("max_displacement2", max_displacement2_);
}

template <int D>
void MolecularDynamics<D>::restore(State<D>& state, const MethodHistory& history) {
    if (history.method != name()) {
        throw SceneError("md: the history to continue is " + history.method + "'s, not md's");
    }
    // The scene continued may drive the boundary otherwise than the one that wrote the frame.
    boundary_.resume(state);
    state_ = &state;
    const std::size_t n = state.size();
    step_ = history.get_scalar<std::uint64_t>("step");
    timestep_ = history.get_scalar<double>("timestep");
    previous_half_ = history.get_scalar<double>("previous_half");
    max_displacement2_ = history.get_scalar<double>("max_displacement2");
    const std::vector<Vec<D>> v = history.get<Vec<D>>("grain_velocity_half", n);
    const std::vector<Vec<D>> v_end = history.get<Vec<D>>("grain_velocity_end", n);
    const std::vector<Spin<D>> w = history.get<Spin<D>>("grain_spin_half", n);
    const std::vector<Spin<D>> w_end = history.get<Spin<D>>("grain_spin_end", n);
    for (std::size_t i = 0; i < n; ++i) {
        grains_.sphere[i].x = state.position[i];
        grains_.body[i] = MdBody<D>{v[i], v_end[i], w[i], w_end[i]};
    }
    grains_.force = history.get<Vec<D>>("grain_force", n);
    grains_.torque = history.get<Spin<D>>("grain_torque", n);
    grains_.dissipated = history.get<double>("grain_dissipated", n);
    grains_.boundary_work = history.get<double>("grain_boundary_work", n);
    grains_.loaded_as_second = history.get<std::uint8_t>("grain_loaded_as_second", n);
    // Every orientation was brought up to date at the frame's instant (synchronise).
    grains_.orientation_step.assign(n, step_);
    wall_v_ = history.get<Vec<D>>("wall_velocity_half", scene_.walls.size());
    body_v_ = history.get<Vec<D>>("body_velocity_half", scene_.bodies.size());
    body_v_end_ = history.get<Vec<D>>("body_velocity_end", scene_.bodies.size());

    list_.restore(history, state);
    ContactNetwork<D>& network = list_.network();
    const std::size_t m = network.size();
    const std::vector<Vec<D>> force = history.get<Vec<D>>("contact_force", m);
    const std::vector<Vec<D>> spring = history.get<Vec<D>>("contact_spring", m);
    const std::vector<std::uint8_t> status = history.get<std::uint8_t>("contact_status", m);
    for (std::size_t c = 0; c < m; ++c) {
        if (status[c] > 2) {
            throw SceneError("md: contact " + std::to_string(c) + " of the history has status " +
                             std::to_string(status[c]) + " (0, 1 or 2)");
        }
        network.force()[c] = force[c];
        network.tangential_history()[c] = spring[c];
        network.status()[c] = static_cast<ContactStatus>(status[c]);
    }
    // The gaps of the touching contacts are those of the evaluation the history was saved
    // after (same positions, same formulas); the normals are the history's.
    measure_contact_geometry(list_, scene_, state, [this](std::uint32_t i) -> const MdSphere<D>& {
        return grains_.sphere[i];
    });
    const std::vector<Vec<D>> normal = history.get<Vec<D>>("contact_normal", m);
    std::copy(normal.begin(), normal.end(), network.normal().begin());
    contacts_.torque_j = history.get<Spin<D>>("contact_torque_j", m);
    if (model_.law == NormalLaw::hertz) {
        contacts_.overlap = history.get<double>("contact_overlap", m);
    } else {
        contacts_.dashpot_phase = history.get<std::uint8_t>("contact_dashpot_phase", m);
    }
    set_contact_parameters(state);
    wall_contacts_.clear();
    const std::span<const ContactKey> keys = network.keys();
    for (std::size_t c = 0; c < keys.size(); ++c) {
        if (keys[c].j >= n) {
            wall_contacts_.push_back(static_cast<std::uint32_t>(c));
        }
    }
}

template <int D>
void MolecularDynamics<D>::advance(State<D>& state, double until) {
    state_ = &state;
    const IntervalSteps steps = steps_over(until - state.time, model_.timestep);
    if (steps.count == 0) {
        return;
    }
    // Every orientation and synchronous velocity was brought up to date at the last instant
    // (synchronise), so the step may change here. A stop request ends the advance after the
    // current step, with forces evaluated and the state synchronised as at an output instant.
    timestep_ = steps.timestep;
    const double start = state.time;
    std::uint64_t taken = 0;
    auto time_after = [&] { // the time reached by the step just taken; the instant itself last
        ++taken;
        return taken == steps.count ? until : start + static_cast<double>(taken) * timestep_;
    };
    if (fused_) {
        // One pass a step (fused_pass): the first update and the last evaluation of the advance
        // stand alone, the evaluations and updates between them are paired.
        // A step sampled inside the interval (Method::set_step_sampler) has its evaluation and
        // update apart, the same numbers in the same order as the fused pass.
        update(state);
        finish_step(state, time_after());
        while (taken < steps.count && !this->stop_requested()) {
            if (this->sample_due(step_)) {
                evaluate_forces(state, timestep_);
                sample(state);
                update(state);
            } else {
                fused_pass(state);
            }
            finish_step(state, time_after());
        }
        evaluate_forces(state, timestep_);
    } else {
        while (taken < steps.count && !this->stop_requested()) {
            update(state);
            finish_step(state, time_after());
            evaluate_forces(state, timestep_);
            if (taken < steps.count && !this->stop_requested() && this->sample_due(step_)) {
                sample(state);
            }
        }
    }
    synchronise(state);
}

template <int D>
void MolecularDynamics<D>::finish_step(State<D>& state, double time) {
    ++step_;
    state.time = time;
    for (std::size_t w = 0; w < scene_.walls.size(); ++w) {
        const Wall<D>& wall = scene_.walls[w];
        if (wall.load_controlled()) {
            state.wall_point[w] += timestep_ * wall_v_[w];
        } else {
            state.wall_point[w] = boundary_.imposed_wall_point(w, state.time);
        }
        state.wall_velocity[w] = wall_v_[w];
    }
    for (std::size_t b = 0; b < scene_.bodies.size(); ++b) {
        // Force axes by the leapfrog's drift, velocity axes exactly.
        Vec<D>& x = state.body_displacement[b];
        x += timestep_ * body_v_[b];
        const Vec<D> imposed = boundary_.imposed_body_displacement(b, state.time);
        for (int a = 0; a < D; ++a) {
            if (scene_.bodies[b].control[a] == AxisControl::velocity) {
                x[a] = imposed[a];
            }
        }
        state.body_velocity[b] = body_v_[b];
    }
    if (list_.moving_cell) {
        boundary_.advance_cell(state.cell, timestep_);
        list_.refresh(state);
    }
    if (list_.stale(max_displacement2_, state)) {
        rebuild(state);
    }
    this->tick_progress(state.time);
}

template <int D>
std::vector<std::string> MolecularDynamics<D>::warnings() const {
    std::vector<std::string> out;
    for (const std::string* notice : {&model_.timestep_notice, &servo_notice_}) {
        if (!notice->empty()) {
            out.push_back(*notice);
        }
    }
    return out;
}

template <int D>
inline void MolecularDynamics<D>::total_force(std::size_t i, Vec<D>& force, Spin<D>& torque) const {
    // Grain i's own share, summed by the contact loop, then the shares of the contacts where it
    // is the second body, in ascending contact order. A grain that is the second body of no
    // touching contact (the usual case in a gas) has nothing to gather. Otherwise most of its
    // candidates are still open: their status (one byte a contact) is read first, so that only
    // touching contacts fetch their force and torque (48 bytes each, scattered).
    force = grains_.force[i];
    torque = grains_.torque[i];
    if (grains_.loaded_as_second[i] == 0) {
        return;
    }
    const std::span<const Vec<D>> f = list_.network().force();
    const std::span<const ContactStatus> status = list_.network().status();
    for (std::uint32_t k = list_.j_first[i]; k < list_.j_first[i + 1]; ++k) {
        const std::uint32_t c = list_.j_contacts[k];
        if (status[c] == ContactStatus::open) {
            continue;
        }
        force += f[c];
        torque += contacts_.torque_j[c];
    }
}

template <int D>
inline double MolecularDynamics<D>::update_grain(State<D>& state, std::size_t i, double kick,
                                                 std::size_t& bad) {
    const double dt = timestep_;
    const double half = 0.5 * dt;
    MdBody<D>& b = grains_.body[i];
    const double inverse_mass = grains_.inverse_mass[i];
    if (inverse_mass > 0.0) {
        Vec<D> force;
        Spin<D> torque;
        total_force(i, force, torque);
        const Vec<D> a = inverse_mass * force + scene_.gravity;
        const Spin<D> alpha = grains_.inverse_inertia[i] * torque;
        const Spin<D> w = b.w + kick * alpha;
        if (w != b.w) { // a double, or Eigen's coefficient-wise comparison
            catch_up_orientation(state, i);
            b.w = w;
        }
        b.v += kick * a;
        b.v_end = b.v + half * a;
        b.w_end = b.w + half * alpha;
        // More than a diameter in one step, or anything not finite, is a divergence (a
        // non-finite force makes v non-finite, |ω|² is infinite or NaN with any component of
        // ω, and the comparisons are false for a NaN).
        const double d = 2.0 * grains_.sphere[i].radius;
        if (!(squared_norm(b.w) < std::numeric_limits<double>::infinity()) ||
            !((b.v * dt).squaredNorm() <= d * d)) {
            bad = std::min(bad, i);
        }
    }
    Vec<D>& x = grains_.sphere[i].x;
    x += dt * b.v;
    return (x - list_.reference()[i]).squaredNorm();
}

template <int D>
void MolecularDynamics<D>::update(State<D>& state) {
    // Velocity Verlet: a half kick after the first evaluation, then the two half kicks between
    // two evaluations fused into one. Gravity is added here as an acceleration, not by the
    // contact loop as a force (one array less to stream through every step).
    const double kick = previous_half_ + 0.5 * timestep_;
    previous_half_ = 0.5 * timestep_;
    move_boundary(state, kick);
    if (scene_.cell.any_stress_axis()) {
        boundary_.set_stress_rates(state.cell, cell_normal_stress(state));
    }
    const std::size_t n = grains_.body.size();
    double max2 = 0.0;
    std::size_t bad = n;
#pragma omp parallel for schedule(static) reduction(max                                            \
                                                    : max2)                                        \
    reduction(min                                                                                  \
              : bad) if (n >= parallel_threshold)
    for (std::size_t i = 0; i < n; ++i) {
        max2 = std::max(max2, update_grain(state, i, kick, bad));
    }
    max_displacement2_ = max2;
    if (bad < n) {
        check_divergence(state, bad);
    }
}

template <int D>
void MolecularDynamics<D>::fused_pass(State<D>& state) {
    // On one thread, the evaluation at t_k and the update to t_{k+1} run as one loop over the
    // grains in ascending order: grain i's contacts (with grains j > i, still at t_k), then
    // grain i's update, whose force is then complete — its own share was just summed, and the
    // shares of its contacts (k', i) were stored when grains k' < i were visited. Each grain's
    // data is thus fetched once a step instead of twice. Every contact and every grain computes
    // the same numbers in the same order as the two separate loops (bitwise the same run, tested
    // against 2 threads).
    const std::size_t n = grains_.body.size();
    const MdStepContext ctx{timestep_, timestep_, model_.friction, model_.kn, model_.kt};
    std::fill(grains_.loaded_as_second.begin(), grains_.loaded_as_second.end(), 0);
    const double kick = previous_half_ + 0.5 * timestep_;
    previous_half_ = 0.5 * timestep_;
    move_boundary(state, kick);
    const MdLoopArrays<D> arrays(scene_, state, grains_, contacts_, list_, wall_v_);
    double max2 = 0.0;
    std::size_t bad = n;
    auto run = [&]<NormalLaw Law, bool Cohesive>() {
        for (std::size_t i = 0; i < n; ++i) {
            contact_forces_of<D, Law, Cohesive>(static_cast<std::uint32_t>(i), ctx, arrays);
            max2 = std::max(max2, update_grain(state, i, kick, bad));
        }
    };
    with_law(run);
    max_displacement2_ = max2;
    if (bad < n) {
        check_divergence(state, bad);
    }
}

template <int D>
void MolecularDynamics<D>::check_divergence(const State<D>& state, std::size_t i) const {
    const MdBody<D>& b = grains_.body[i];
    const double radius = grains_.sphere[i].radius;
    Vec<D> force;
    Spin<D> torque;
    total_force(i, force, torque);
    force += scene_.grains.mass[i] * scene_.gravity;
    throw RunFailure("md diverged at step " + std::to_string(step_ + 1) + " (t = " +
                     six_digits(state.time + timestep_) + "): grain " + std::to_string(i) +
                     (finite<D>(force) && finite_spin(torque)
                          ? " would move by " + six_digits(b.v.norm() * timestep_ / (2 * radius)) +
                                " diameters in one step (|F| = " + six_digits(force.norm()) + ")"
                          : " has a non-finite force") +
                     "; the time step may be too large or the grains too soft");
}

template <int D>
void MolecularDynamics<D>::catch_up_orientation(State<D>& state, std::size_t i) {
    const std::uint64_t steps = step_ - grains_.orientation_step[i];
    if (steps > 0) {
        state.orientation[i] = rotated(state.orientation[i], grains_.body[i].w,
                                       static_cast<double>(steps) * timestep_);
        grains_.orientation_step[i] = step_;
    }
}

template <int D>
void MolecularDynamics<D>::synchronous_motion(State<D>& state, std::size_t i) const {
    const double half = previous_half_;
    const MdBody<D>& b = grains_.body[i];
    state.position[i] = grains_.sphere[i].x;
    const double inverse_mass = grains_.inverse_mass[i];
    if (half > 0.0 && inverse_mass > 0.0) {
        Vec<D> force;
        Spin<D> torque;
        total_force(i, force, torque);
        state.velocity[i] = b.v + half * (inverse_mass * force + scene_.gravity);
        state.angular_velocity[i] = b.w + (half * grains_.inverse_inertia[i]) * torque;
    } else {
        state.velocity[i] = b.v;
        state.angular_velocity[i] = b.w;
    }
}

template <int D>
void MolecularDynamics<D>::synchronise(State<D>& state) {
    for (std::size_t i = 0; i < grains_.body.size(); ++i) {
        catch_up_orientation(state, i);
        synchronous_motion(state, i);
    }
    synchronise_boundary(state);
}

template <int D>
void MolecularDynamics<D>::sample(State<D>& state) {
    // The stepping reads the grains' own arrays, never state.position or state.velocity, so
    // writing them here leaves the run's steps as they are.
    for (std::size_t i = 0; i < grains_.body.size(); ++i) {
        synchronous_motion(state, i);
    }
    this->sample_step(state);
}

template <int D>
void MolecularDynamics<D>::synchronise_boundary(State<D>& state) {
    // Loads at t_k, and synchronous velocities: imposed ones at t_k, a servo's from the load at
    // t_k, a mass's by the half kick that ends the leapfrog's step (as for grains).
    boundary_loads(state);
    const double half = previous_half_;
    const std::size_t n = grains_.body.size();
    const std::span<const ContactKey> keys = list_.network().keys();
    const std::span<const ContactStatus> status = list_.network().status();
    for (std::size_t w = 0; w < scene_.walls.size(); ++w) {
        const Wall<D>& wall = scene_.walls[w];
        if (!wall.load_controlled()) {
            state.wall_velocity[w] = wall.velocity;
            continue;
        }
        if (wall.servo_gain > 0.0) {
            double damping = 0.0, stiffness = 0.0;
            for (const std::uint32_t c : wall_contacts_) {
                if (keys[c].j - n == w && status[c] != ContactStatus::open) {
                    damping += contacts_.damping[c];
                    stiffness += contact_stiffness(c);
                }
            }
            check_servo("wall " + std::to_string(w), wall.servo_gain, damping, stiffness);
        }
        const LoadResponse r = wall.response();
        const double load = state.wall_force[w].dot(wall.normal);
        const double vn = r.servo()
                              ? r.respond(0.0, load, half)
                              : wall_v_[w].dot(wall.normal) + half * (r.external + load) / r.mass;
        state.wall_velocity[w] = boundary_.imposed_wall_velocity(w) + vn * wall.normal;
    }
    for (std::size_t b = 0; b < scene_.bodies.size(); ++b) {
        const Body<D>& body = scene_.bodies[b];
        if (body.any_force_axis() && body.servo_gain > 0.0) {
            double damping = 0.0, stiffness = 0.0;
            const auto add = [&](std::uint32_t c) {
                if (status[c] != ContactStatus::open) {
                    damping += contacts_.damping[c];
                    stiffness += contact_stiffness(c);
                }
            };
            for (const std::uint32_t i : boundary_.grains_of(b)) {
                for (std::uint32_t c = list_.first[i]; c < list_.first[i + 1]; ++c) {
                    add(c);
                }
                for (std::uint32_t k = list_.j_first[i]; k < list_.j_first[i + 1]; ++k) {
                    add(list_.j_contacts[k]);
                }
            }
            check_servo("body " + std::to_string(b), body.servo_gain, damping, stiffness);
        }
        Vec<D> v = boundary_.imposed_body_velocity(b, state.time);
        for (int a = 0; a < D; ++a) {
            if (body.control[a] == AxisControl::force) {
                const LoadResponse r = body.response(a);
                const double load = state.body_force[b][a];
                v[a] = r.servo() ? r.respond(0.0, load, half)
                                 : body_v_[b][a] + half * (r.external + load) / r.mass;
            }
        }
        state.body_velocity[b] = v;
        for (const std::uint32_t i : boundary_.grains_of(b)) {
            state.velocity[i] = v;
        }
    }
}

template <int D>
Vec<D> MolecularDynamics<D>::cell_normal_stress(const State<D>& state) const {
    // σ_aa = (1/V) [Σ_c f_a ℓ_a + Σ_i m δv_a²] (compression positive): contact forces of the
    // last evaluation with their branch vectors, and the free grains' velocities relative to the
    // cell's mean flow (end-of-step estimates, synchronous with the forces).
    const std::size_t n = grains_.body.size();
    const std::span<const ContactKey> keys = list_.network().keys();
    const std::span<const ContactStatus> status = list_.network().status();
    const std::span<const Vec<D>> force = list_.network().force();
    Vec<D> sum = contact_stress_diagonal(list_, scene_, [&](std::size_t c, Vec<D>& f) {
        f = force[c];
        return status[c] != ContactStatus::open;
    });
    for (std::size_t i = 0; i < n; ++i) {
        if (grains_.inverse_mass[i] > 0.0) {
            const Vec<D> dv =
                grains_.body[i].v_end - state.cell.affine_velocity(grains_.sphere[i].x);
            sum += scene_.grains.mass[i] * dv.cwiseProduct(dv);
        }
    }
    return sum / state.cell.length().prod();
}

template <int D>
double MolecularDynamics<D>::contact_stiffness(std::uint32_t c) const {
    if (model_.law == NormalLaw::linear) {
        return model_.kn;
    }
    return 1.5 * contacts_.normal_stiffness[c] * std::sqrt(std::max(contacts_.overlap[c], 0.0));
}

template <int D>
void MolecularDynamics<D>::check_servo(const std::string& what, double gain, double damping,
                                       double stiffness) {
    // The explicit servo v_{k+1/2} = (F_ext + F_k)/g_p on contacts of total damping A and
    // stiffness K is stable for g_p > A + Δt K/2 (docs/theory/boundaries.md, "Servo"); below,
    // the boundary chatters instead of holding its load.
    const double bound = damping + 0.5 * timestep_ * stiffness;
    if (gain > bound || !servo_notice_.empty()) {
        return;
    }
    servo_notice_ = "md: the servo of " + what + " is unstable at t = " + six_digits(state_->time) +
                    ": servo_gain = " + six_digits(gain) +
                    " is below the damping of its contacts plus Δt K/2 = " + six_digits(bound) +
                    "; raise servo_gain above it, or give the boundary a mass";
}

template <int D>
void MolecularDynamics<D>::boundary_loads(State<D>& state) {
    // Loads of the last evaluation: f_c is exerted by grain i on body j, so a wall's load is
    // the sum of its contacts' f_c; a body's, the total force on its grains.
    const std::size_t n = grains_.body.size();
    const std::span<const ContactKey> keys = list_.network().keys();
    const std::span<const Vec<D>> f = list_.network().force();
    for (Vec<D>& w : state.wall_force) {
        w.setZero();
    }
    for (const std::uint32_t c : wall_contacts_) {
        state.wall_force[keys[c].j - n] += f[c];
    }
    if (scene_.bodies.empty()) {
        return;
    }
    grain_force_.resize(n);
    grain_torque_.resize(n);
    for (std::size_t b = 0; b < scene_.bodies.size(); ++b) {
        for (const std::uint32_t i : boundary_.grains_of(b)) {
            total_force(i, grain_force_[i], grain_torque_[i]);
        }
    }
    boundary_.body_loads(grain_force_, grain_torque_, state);
}

template <int D>
void MolecularDynamics<D>::move_boundary(State<D>& state, double kick) {
    // Velocities of walls and bodies over the step from t_k (core/boundary.hpp): imposed axes
    // from their program, force axes by LoadResponse with the loads of the evaluation at t_k
    // (the leapfrog's kick: a servo's v = (F_ext + F_k)/g_p, a mass's v += kick (F_ext + F_k)/M).
    if (boundary_.any_load_control()) {
        boundary_loads(state);
    }
    const double dt = timestep_, t = state.time;
    for (std::size_t w = 0; w < scene_.walls.size(); ++w) {
        const Wall<D>& wall = scene_.walls[w];
        if (!wall.load_controlled()) {
            wall_v_[w] = wall.velocity;
            continue;
        }
        const double vn = wall_v_[w].dot(wall.normal);
        const double load = state.wall_force[w].dot(wall.normal);
        wall_v_[w] = boundary_.imposed_wall_velocity(w) +
                     wall.response().respond(vn, load, kick) * wall.normal;
    }
    for (std::size_t b = 0; b < scene_.bodies.size(); ++b) {
        const Body<D>& body = scene_.bodies[b];
        const Vec<D> mean = (boundary_.imposed_body_displacement(b, t + dt) -
                             boundary_.imposed_body_displacement(b, t)) /
                            dt;
        const Vec<D> end = boundary_.imposed_body_velocity(b, t + dt);
        for (int a = 0; a < D; ++a) {
            if (body.control[a] == AxisControl::velocity) {
                body_v_[b][a] = mean[a];
                body_v_end_[b][a] = end[a];
                continue;
            }
            const LoadResponse r = body.response(a);
            const double load = state.body_force[b][a];
            body_v_[b][a] = r.respond(body_v_[b][a], load, kick);
            body_v_end_[b][a] =
                r.servo() ? body_v_[b][a] : body_v_[b][a] + 0.5 * dt * (r.external + load) / r.mass;
        }
        for (const std::uint32_t i : boundary_.grains_of(b)) {
            grains_.body[i].v = body_v_[b];
            grains_.body[i].v_end = body_v_end_[b];
        }
    }
}

template <int D>
void MolecularDynamics<D>::rebuild(State<D>& state) {
    const std::size_t n = state.size();
    positions_.resize(n);
    for (std::size_t i = 0; i < n; ++i) {
        positions_[i] = grains_.sphere[i].x;
    }
    list_.rebuild(positions_, state);
    for (std::size_t i = 0; i < n; ++i) {
        grains_.sphere[i].x = positions_[i];
    }
    // A grain wrapped across a face of a moving cell became its image: its velocity jumped,
    // and the kinetic energy it gained or lost, m (v·δv + |δv|²/2) at the step's end, is work of
    // the cell.
    for (const auto& change : list_.velocity_changes) {
        const std::uint32_t i = change.grain;
        if (grains_.inverse_mass[i] > 0.0) {
            MdBody<D>& b = grains_.body[i];
            grains_.boundary_work[i] +=
                scene_.grains.mass[i] * (b.v_end.dot(change.dv) + 0.5 * change.dv.squaredNorm());
            b.v += change.dv;
            b.v_end += change.dv;
        }
    }
    list_.network().carry(contacts_.torque_j, zero_spin<D>());
    if (model_.law == NormalLaw::hertz) {
        list_.network().carry(contacts_.overlap, 0.0);
    } else {
        list_.network().carry(contacts_.dashpot_phase, std::uint8_t{0});
    }
    set_contact_parameters(state);
    wall_contacts_.clear();
    const std::span<const ContactKey> keys = list_.network().keys();
    for (std::size_t c = 0; c < keys.size(); ++c) {
        if (keys[c].j >= n) {
            wall_contacts_.push_back(static_cast<std::uint32_t>(c));
        }
    }
    max_displacement2_ = 0.0;
}

template <int D>
void MolecularDynamics<D>::set_contact_parameters(const State<D>& state) {
    const std::size_t n = state.size();
    const std::span<const ContactKey> keys = list_.network().keys();
    const std::size_t m = keys.size();
    MdContacts<D>& c = contacts_;
    const MdModel<D>& md = model_;
    const bool hertz = md.law == NormalLaw::hertz;
    c.damping.resize(m);
    c.inverse_reduced_mass.resize(hertz ? 0 : m);
    c.normal_stiffness.resize(hertz ? m : 0);
    c.tangential_stiffness.resize(hertz ? m : 0);
    c.cohesion.resize(md.cohesion > 0.0 ? m : 0);

    const auto& d = scene_.grains.diameter;
    for (std::size_t k = 0; k < m; ++k) {
        const ContactKey& key = keys[k];
        const std::uint32_t i = key.i, j = key.j;
        const bool wall = j >= n;
        const double ri = grains_.sphere[i].radius;
        double inverse_mass_sum = grains_.inverse_mass[i];
        double r_star, d_star;
        hertz_mindlin::Material other = md.grain_material;
        if (wall) {
            r_star = ri;
            d_star = 2.0 * d[i];
            if (!md.wall_material.empty()) {
                other = md.wall_material[j - n];
            }
        } else {
            const double rj = grains_.sphere[j].radius;
            inverse_mass_sum += grains_.inverse_mass[j];
            r_star = ri * rj / (ri + rj);
            d_star = 2.0 * d[i] * d[j] / (d[i] + d[j]);
        }
        const double m_star = 1.0 / inverse_mass_sum; // a fixed body has 1/m = 0
        if (!hertz) {
            c.damping[k] = md.damping_ratio * 2.0 * std::sqrt(m_star * md.kn);
            c.inverse_reduced_mass[k] = inverse_mass_sum;
        } else {
            const hertz_mindlin::PairStiffness s =
                hertz_mindlin::pair_stiffness(md.grain_material, other, r_star);
            c.normal_stiffness[k] = s.normal;
            c.tangential_stiffness[k] = s.tangential;
            c.damping[k] = md.hertz_damping * std::sqrt(m_star * s.normal);
        }
        if (md.cohesion > 0.0) {
            c.cohesion[k] = md.cohesion * std::sqrt(d_star);
        }
    }
}

template <int D>
template <class Run>
void MolecularDynamics<D>::with_law(Run& run) const {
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
void MolecularDynamics<D>::evaluate_forces(const State<D>& state, double elapsed) {
    const std::size_t n = state.size();
    const MdStepContext ctx{timestep_, elapsed, model_.friction, model_.kn, model_.kt};
    std::fill(grains_.loaded_as_second.begin(), grains_.loaded_as_second.end(), 0);
    const MdLoopArrays<D> arrays(scene_, state, grains_, contacts_, list_, wall_v_);
    // Blocks of grains, so that the arrays' addresses are read once per block, not per grain.
    constexpr std::size_t block = 256;
    const std::size_t blocks = (n + block - 1) / block;
    auto run = [&]<NormalLaw Law, bool Cohesive>() {
#pragma omp parallel for schedule(static) if (n >= parallel_threshold)
        for (std::size_t b = 0; b < blocks; ++b) {
            contact_forces<D, Law, Cohesive>(
                static_cast<std::uint32_t>(b * block),
                static_cast<std::uint32_t>(std::min(n, (b + 1) * block)), ctx, arrays);
        }
    };
    with_law(run);
}

template <int D>
double MolecularDynamics<D>::elastic_energy() const {
    // Σ over touching contacts of K_N h²/2 or (2/5) k h^{5/2}, − (2/3) γ √d* h^{3/2}, and
    // ‖F_T‖²/2k_t, at the configuration of the last evaluation (the current one).
    const std::span<const ContactKey> keys = list_.network().keys();
    const std::span<const ContactStatus> status = list_.network().status();
    const std::span<const Vec<D>> history = list_.network().tangential_history();
    const std::span<const double> gap = list_.network().gap();
    double energy = 0.0;
    for (std::size_t c = 0; c < keys.size(); ++c) {
        if (status[c] == ContactStatus::open) {
            continue;
        }
        const double h = -gap[c];
        double kt;
        if (model_.law == NormalLaw::linear) {
            energy += 0.5 * model_.kn * h * h;
            kt = model_.kt;
        } else {
            energy += 0.4 * contacts_.normal_stiffness[c] * h * h * std::sqrt(h);
            kt = contacts_.tangential_stiffness[c] * std::sqrt(h);
        }
        if (model_.cohesion > 0.0) {
            energy -= 2.0 / 3.0 * contacts_.cohesion[c] * h * std::sqrt(h);
        }
        if (kt > 0.0) {
            energy += 0.5 * history[c].squaredNorm() / kt;
        }
    }
    return energy;
}

template <int D>
void MolecularDynamics<D>::series_values(std::span<double> out) const {
    double dissipated = 0.0, work = 0.0;
    std::size_t touching = 0, sliding = 0;
    for (const ContactStatus s : list_.network().status()) {
        touching += s != ContactStatus::open;
        sliding += s == ContactStatus::sliding;
    }
    for (std::size_t i = 0; i < grains_.dissipated.size(); ++i) {
        dissipated += grains_.dissipated[i];
        work += grains_.boundary_work[i];
    }
    double elastic = 0.0, mechanical = 0.0;
    if (state_ != nullptr) {
        elastic = elastic_energy();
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
    out[6] = static_cast<double>(list_.rebuilds());
    out[7] = timestep_;
}

template <int D>
void MolecularDynamics<D>::contacts(const State<D>& state, FrameContacts<D>& out) const {
    out.clear();
    const std::span<const ContactKey> keys = list_.network().keys();
    const std::span<const ContactStatus> status = list_.network().status();
    const std::span<const Vec<D>> force = list_.network().force();
    for (std::size_t c = 0; c < keys.size(); ++c) {
        if (status[c] == ContactStatus::open) {
            continue;
        }
        const ContactKey& key = keys[c];
        append_contact_identity(out, key, state);
        out.normal.push_back(list_.network().normal()[c]);
        out.force.push_back(force[c]);
        out.gap.push_back(list_.network().gap()[c]);
        out.status.push_back(static_cast<std::uint8_t>(status[c]));
    }
}

template class MolecularDynamics<2>;
template class MolecularDynamics<3>;

} // namespace grains
