#include "solvers/cd/contact_dynamics.hpp"

#include "core/boundary_motion.hpp"
#include "core/contact_components.hpp"
#include "core/contact_geometry_stage.hpp"
#include "core/errors.hpp"
#include "core/initial_overlaps.hpp"
#include "core/number_text.hpp"
#include "core/step_grid.hpp"

#include <omp.h>

#include <algorithm>
#include <cmath>
#include <numeric>

namespace grains {

namespace {

// Predicted gaps below this fraction of a diameter close within the step (round-off guard).
constexpr double activation_tolerance = 1e-10;

} // namespace

template <int D>
ContactDynamics<D>::ContactDynamics(const Scene<D>& scene)
    : scene_(scene), nominal_dt_(scene.cd.timestep), dt_(scene.cd.timestep), theta_(scene.cd.theta),
      list_(scene,
            scene.cd.detection_distance > 0.0 ? scene.cd.detection_distance : default_skin(scene)),
      boundary_(scene) {
    if (!(dt_ > 0.0)) {
        throw SceneError("cd: [cd] timestep is required (a fixed step > 0)");
    }
    if (scene.cell.moving() && !scene.bodies.empty()) {
        throw SceneError("cd: rigid bodies ([[body]]) in a moving [cell] are not run by cd: a "
                         "body's grains are placed by the images of a cell at rest");
    }
    if (!scene.cd.fclib_dump.empty() && boundary_.any_load_control()) {
        throw SceneError("cd: [cd] fclib_dump writes grains and fixed walls only; this scene has a "
                         "force-controlled body axis or a load-controlled wall, whose compliance "
                         "an FCLib problem of this build does not carry");
    }
    const StepChoice grid = step_dividing(scene.output_interval, dt_);
    if (grid.adjusted) {
        timestep_notice_ =
            "cd: [cd] timestep = " + six_digits(dt_) +
            " does not divide output_interval = " + six_digits(scene.output_interval) +
            ": cd steps by " + six_digits(grid.timestep) + " (" +
            std::to_string(grid.steps_per_interval) +
            " steps an interval), so that its frames fall on the output instants";
    }
    nominal_dt_ = dt_ = grid.timestep;
    // The drive's filter: 50 steps unless given (docs/theory/boundaries.md, "Choosing η in cd").
    stress_filter_time_ =
        scene.cd.stress_filter_time >= 0.0 ? scene.cd.stress_filter_time : 50.0 * nominal_dt_;
    if (scene.grain_count() > 0) {
        // Rigid grains cannot start interpenetrating; the small overlaps a cd run itself leaves
        // (its constraints act on velocities, not positions) are accepted, so that a settled
        // state can be run again.
        const InitialOverlaps overlaps =
            find_initial_overlaps(scene, 5, std::max(scene.cd.initial_overlap, overlap_tolerance));
        if (overlaps.count > 0) {
            throw SceneError("cd: " + describe_overlaps(scene, overlaps) +
                             "; rigid grains cannot start interpenetrating (above " +
                             six_digits(scene.cd.initial_overlap) +
                             " of the smaller diameter: [cd] initial_overlap)");
        }
    }
    settings_.kind = scene.cd.solver == "apgd" ? cd::SolverKind::apgd : cd::SolverKind::nsgs;
    settings_.tolerance = scene.cd.tolerance;
    settings_.max_iterations = scene.cd.max_iterations;
    settings_.residual_interval = scene.cd.residual_interval;
    settings_.over_relaxation = scene.cd.over_relaxation;
    settings_.coulomb_correction = scene.cd.apgd_coulomb_correction;
    cohesion_percussion_ = scene.law.cohesion_force * dt_;
    cohesion_range_ = scene.law.cohesion_range;
    const LawParameters& law = scene.law;
    if (law.has_kn() || law.youngs_modulus > 0.0) {
        ignored_.push_back("[law] stiffness (kn, kt, youngs_modulus): cd's grains are rigid");
    }
    if (law.cohesion > 0.0) {
        ignored_.push_back("[law] cohesion: the soft-contact cohesion model is md's; cd uses "
                           "cohesion_force and cohesion_range");
    }
    const std::size_t n = scene.grain_count();
    // Slots of the driven boundary after the grains: the bodies with a force axis, then the
    // load-controlled walls.
    constexpr std::uint32_t no_body = cd::BodyProblem<D>::no_body;
    std::size_t slots = 0;
    body_moves_.assign(scene.bodies.size(), 0);
    body_node_.assign(scene.bodies.size(), no_body);
    for (std::size_t b = 0; b < scene.bodies.size(); ++b) {
        if (scene.bodies[b].any_force_axis()) {
            body_moves_[b] = 1;
            body_node_[b] = static_cast<std::uint32_t>(n + slots++);
        }
    }
    wall_moves_.assign(scene.walls.size(), 0);
    wall_node_.assign(scene.walls.size(), no_body);
    for (std::size_t w = 0; w < scene.walls.size(); ++w) {
        if (scene.walls[w].load_controlled()) {
            wall_moves_[w] = 1;
            wall_node_[w] = static_cast<std::uint32_t>(n + slots++);
        }
    }
    node_.resize(n);
    in_body_.assign(n, 0);
    for (std::size_t i = 0; i < n; ++i) {
        const std::int32_t b = scene.grains.body.empty() ? -1 : scene.grains.body[i];
        in_body_[i] = b >= 0;
        node_[i] = b >= 0 ? body_node_[static_cast<std::size_t>(b)] : static_cast<std::uint32_t>(i);
    }
    problem_.grains = static_cast<std::uint32_t>(n);
    problem_.compliance.assign(slots, cd::Block<D>::Zero());
    slot_velocity_.assign(slots, Vec<D>::Zero());
    problem_.v.assign(n + slots, Vec<D>::Zero());
    problem_.v_free.assign(n + slots, Vec<D>::Zero());
    problem_.w.assign(n + slots, zero_spin<D>());
    problem_.w_free.assign(n + slots, zero_spin<D>());
    problem_.inverse_mass.assign(n + slots, 0.0);
    problem_.inverse_inertia.assign(n + slots, 0.0);
    for (std::size_t i = 0; i < n; ++i) {
        // A grain of a rigid body moves with its body: no response of its own.
        const bool fixed = scene.boundary_grain(i);
        problem_.inverse_mass[i] = fixed ? 0.0 : 1.0 / scene.grains.mass[i];
        problem_.inverse_inertia[i] = fixed ? 0.0 : 1.0 / scene.grains.inertia[i];
    }
    workspaces_.resize(static_cast<std::size_t>(omp_get_max_threads()));
}

template <int D>
std::vector<std::string> ContactDynamics<D>::series_names() const {
    return {"active_contacts",      "sticking_contacts",     "sliding_contacts",
            "solver_iterations",    "solver_iterations_max", "solver_residual",
            "unconverged_steps",    "neighbour_rebuilds",    "timestep",
            "dissipated_energy",    "boundary_work",         "energy_balance",
            "numerical_dissipation"};
}

template <int D>
void ContactDynamics<D>::start(State<D>& state) {
    step_ = 0;
    state.time = 0.0;
    boundary_.start(state);
    wall_shift_.assign(scene_.walls.size(), 0.0);
    rebuild(state);
    percussion_.assign(list_.size(), Vec<D>::Zero());
    active_.assign(list_.size(), -1);
    candidate_.clear();
    size_interval_sums(state);
    // No percussion is known before the first step: a stress axis starts at rest (L̇ = 0), its
    // filter at the target.
    cell_stress_ = drive_stress_ = scene_.cell.stress;
    max_displacement2_ = 0.0;
    // The energies count from the state after the first rebuild (which wraps the grains).
    dissipated_ = numerical_dissipation_ = boundary_work_ = 0.0;
    set_mechanical_energy(state);
}

template <int D>
void ContactDynamics<D>::history(const State<D>& state, MethodHistory& out) const {
    (void)state;
    out.clear();
    out.method = name();
    list_.save(out);
    out.put("percussion", percussion_);
    out.put("wall_shift", wall_shift_);
    out.put_scalar<Vec<D>>("cell_stress", cell_stress_);
    out.put_scalar<Vec<D>>("cell_drive_stress", drive_stress_);
    out.put_scalar("dissipated_energy", dissipated_);
    out.put_scalar("numerical_dissipation", numerical_dissipation_);
    out.put_scalar("boundary_work", boundary_work_);
    out.put_scalar("max_displacement2", max_displacement2_);
    out.put_scalar<double>("step", static_cast<double>(step_));
    out.put_scalar("timestep", dt_);
    out.put_scalar<double>("unconverged_steps", static_cast<double>(unconverged_steps_));
    out.put_scalar("worst_residual", worst_residual_);
}

template <int D>
void ContactDynamics<D>::restore(State<D>& state, const MethodHistory& history) {
    if (history.method != name()) {
        throw SceneError("cd: the history to continue is " + history.method + "'s, not cd's");
    }
    // The scene continued may drive the boundary otherwise than the one that wrote the frame.
    boundary_.resume(state);
    list_.restore(history, state);
    percussion_ = history.get<Vec<D>>("percussion", list_.size());
    active_.assign(list_.size(), -1);
    candidate_.clear();
    wall_shift_ = history.get<double>("wall_shift", scene_.walls.size());
    cell_stress_ = history.get_scalar<Vec<D>>("cell_stress");
    drive_stress_ = history.get_scalar<Vec<D>>("cell_drive_stress");
    dissipated_ = history.get_scalar<double>("dissipated_energy");
    numerical_dissipation_ = history.get_scalar<double>("numerical_dissipation");
    boundary_work_ = history.get_scalar<double>("boundary_work");
    max_displacement2_ = history.get_scalar<double>("max_displacement2");
    step_ = history.get_scalar<std::uint64_t>("step");
    const double dt = history.get_scalar<double>("timestep");
    if (!(dt > 0.0)) {
        throw SceneError("cd: the history's time step " + six_digits(dt) + " is not positive");
    }
    dt_ = dt;
    cohesion_percussion_ = scene_.law.cohesion_force * dt_;
    unconverged_steps_ = history.get_scalar<std::uint64_t>("unconverged_steps");
    worst_residual_ = history.get_scalar<double>("worst_residual");
    // A frame ends an interval: the continued run starts a new one, with nothing summed yet.
    size_interval_sums(state);
    set_mechanical_energy(state);
}

template <int D>
void ContactDynamics<D>::size_interval_sums(const State<D>& state) {
    impulse_.assign(list_.size(), Vec<D>::Zero());
    engaged_.assign(list_.size(), 0);
    wall_impulse_.assign(scene_.walls.size(), Vec<D>::Zero());
    grain_impulse_.assign(scene_.bodies.empty() ? 0 : state.size(), Vec<D>::Zero());
    grain_angular_impulse_.assign(grain_impulse_.size(), zero_spin<D>());
    reset_interval();
}

template <int D>
void ContactDynamics<D>::rebuild(State<D>& state) {
    positions_ = state.position;
    list_.rebuild(positions_, state);
    state.position = positions_;
    // A grain wrapped across a face of a moving cell became its image: its velocity jumped
    // (core/cell.hpp, Cell::wrap), and the kinetic energy it gained, m (v·δv + |δv|²/2), is
    // work of the cell (as md's).
    for (const auto& change : list_.velocity_changes) {
        const std::uint32_t i = change.grain;
        if (problem_.inverse_mass[i] > 0.0) {
            boundary_work_ += scene_.grains.mass[i] *
                              (state.velocity[i].dot(change.dv) + 0.5 * change.dv.squaredNorm());
            state.velocity[i] += change.dv;
        }
    }
}

template <int D>
void ContactDynamics<D>::advance(State<D>& state, double until) {
    interval_iterations_ = 0;
    interval_max_iterations_ = 0;
    interval_worst_residual_ = 0.0;
    interval_unconverged_ = 0;
    const IntervalSteps steps = steps_over(until - state.time, nominal_dt_);
    if (steps.count == 0) {
        return;
    }
    set_step(steps.timestep);
    const double start = state.time;
    reset_interval();
    for (std::uint64_t k = 1; k <= steps.count && !this->stop_requested(); ++k) {
        step(state, k == steps.count ? until : start + static_cast<double>(k) * dt_);
        this->tick_progress(state.time);
        // A sample inside the interval for the profiles (Method::set_step_sampler): the state
        // is the step's own; the frame's contacts are the interval's means, read at its end.
        if (k < steps.count && this->sample_due(step_)) {
            this->sample_step(state);
        }
    }
    // The frame's forces and loads are means over the time stepped (a stop may end the interval
    // early).
    interval_time_ = state.time - start;
    boundary_loads(state);
    set_mechanical_energy(state);
}

template <int D>
void ContactDynamics<D>::reset_interval() {
    interval_time_ = 0.0;
    for (auto* a : {&impulse_, &wall_impulse_, &grain_impulse_}) {
        std::fill(a->begin(), a->end(), Vec<D>(Vec<D>::Zero()));
    }
    std::fill(grain_angular_impulse_.begin(), grain_angular_impulse_.end(), zero_spin<D>());
    std::fill(engaged_.begin(), engaged_.end(), std::uint8_t{0});
    departed_key_.clear();
    departed_impulse_.clear();
    departed_normal_.clear();
    departed_gap_.clear();
}

template <int D>
void ContactDynamics<D>::depart_contacts(std::span<const ContactKey> old_keys) {
    // After a rebuild, before impulse_ is carried: the old candidates that no new one continues
    // (ContactNetwork::previous_index) and that took part in a step of this interval keep their
    // impulse by key, with the normal and gap of their last step, so that the frame holds it.
    const std::span<const std::int32_t> previous = list_.network().previous_index();
    survives_.assign(old_keys.size(), 0);
    for (const std::int32_t q : previous) {
        if (q >= 0) {
            survives_[static_cast<std::size_t>(q)] = 1;
        }
    }
    for (std::size_t c = 0; c < old_keys.size(); ++c) {
        if (survives_[c] != 0 || engaged_[c] == 0) {
            continue;
        }
        departed_key_.push_back(old_keys[c]);
        departed_impulse_.push_back(impulse_[c]);
        departed_normal_.push_back(old_normal_[c]);
        departed_gap_.push_back(old_gap_[c]);
    }
}

template <int D>
void ContactDynamics<D>::set_step(double dt) {
    if (dt == dt_) {
        return;
    }
    // Percussions are impulses over a step: the warm start and the cohesive percussion F_0 Δt
    // scale with it.
    for (Vec<D>& r : percussion_) {
        r *= dt / dt_;
    }
    dt_ = dt;
    cohesion_percussion_ = scene_.law.cohesion_force * dt_;
}

template <int D>
void ContactDynamics<D>::step(State<D>& state, double time) {
    const std::size_t n = state.size();
    if (list_.stale(max_displacement2_, state)) {
        const ContactNetwork<D>& network = list_.network();
        old_keys_.assign(network.keys().begin(), network.keys().end());
        old_normal_.assign(network.normal().begin(), network.normal().end());
        old_gap_.assign(network.gap().begin(), network.gap().end());
        rebuild(state);
        list_.network().carry(percussion_, Vec<D>(Vec<D>::Zero()));
        depart_contacts(old_keys_);
        list_.network().carry(impulse_, Vec<D>(Vec<D>::Zero()));
        list_.network().carry(engaged_, std::uint8_t{0});
    }
    const bool stress_axes = list_.moving_cell && scene_.cell.any_stress_axis();
    if (stress_axes) {
        // The explicit drive: the rate of this step from the filtered stress of the steps before
        // (docs/theory/boundaries.md, "Choosing η in cd").
        boundary_.set_stress_rates(state.cell, drive_stress_);
        list_.refresh(state);
    }
    // 1. Free velocities.
    for (std::size_t i = 0; i < n; ++i) {
        const bool free = problem_.inverse_mass[i] > 0.0;
        problem_.v_free[i] =
            free ? Vec<D>(state.velocity[i] + dt_ * scene_.gravity) : state.velocity[i];
        problem_.w_free[i] = state.angular_velocity[i];
    }
    free_boundary(state, time);
    // 2–3. Active contacts and their problem, solved by component.
    assemble(state);
    ++step_;
    if (!scene_.cd.fclib_dump.empty() &&
        static_cast<std::int64_t>(step_) == scene_.cd.fclib_dump_step) {
        dump_fclib();
    }
    solve();
    step_energies(state);
    // 4. θ-scheme update of positions, orientations, velocities.
    double max2 = 0.0;
    for (std::size_t i = 0; i < n; ++i) {
        if (in_body_[i]) {
            continue; // moved with its body (move_boundary)
        }
        const Vec<D> v_theta = (1.0 - theta_) * state.velocity[i] + theta_ * problem_.v[i];
        const Spin<D> w_theta = (1.0 - theta_) * state.angular_velocity[i] + theta_ * problem_.w[i];
        state.position[i] += dt_ * v_theta;
        state.orientation[i] = rotated(state.orientation[i], w_theta, dt_);
        state.velocity[i] = problem_.v[i];
        state.angular_velocity[i] = problem_.w[i];
        max2 = std::max(max2, (state.position[i] - list_.reference()[i]).squaredNorm());
    }
    move_boundary(state, time, max2);
    max_displacement2_ = max2;
    state.time = time;
    // Percussions of the step, kept with the candidates for the next warm start, and added to
    // the interval's impulses.
    Vec<D> impulse;
    for (std::size_t c = 0; c < active_.size(); ++c) {
        percussion_[c] =
            active_[c] >= 0 ? r_[static_cast<std::size_t>(active_[c])] : Vec<D>(Vec<D>::Zero());
        if (contact_percussion(c, impulse)) {
            accumulate(c, impulse);
            engaged_[c] = 1;
        }
    }
    if (list_.moving_cell) {
        boundary_.advance_cell(state.cell, dt_);
        list_.refresh(state);
        if (stress_axes) {
            cell_stress_ = cell_normal_stress(state);
            // Backward Euler of τ dσ̄/dt = σ − σ̄: α in (0, 1] for any τ ≥ 0 (τ = 0: σ̄ = σ).
            const double alpha = dt_ / (stress_filter_time_ + dt_);
            drive_stress_ += alpha * (cell_stress_ - drive_stress_);
        }
    }
}

template <int D>
bool ContactDynamics<D>::contact_force(std::size_t c, Vec<D>& force) const {
    // The mean force of the last step, F_cᵀ r_c/Δt.
    if (!contact_percussion(c, force)) {
        return false;
    }
    force /= dt_;
    return true;
}

template <int D>
bool ContactDynamics<D>::contact_percussion(std::size_t c, Vec<D>& percussion) const {
    // The impulse of the last step at candidate c, F_cᵀ r_c exerted by grain i on body j (r_N
    // less F_0 Δt on a cohesive contact), in the frame of its normal at x_k.
    const std::span<const double> gap = list_.network().gap();
    const bool cohesive = cohesion_range_ > 0.0 && c < gap.size() && gap[c] < cohesion_range_;
    if (active_[c] < 0 && !cohesive) {
        return false;
    }
    Vec<D> r = active_[c] >= 0 ? r_[static_cast<std::size_t>(active_[c])] : Vec<D>::Zero();
    if (cohesive) {
        r[0] -= cohesion_percussion_;
    }
    percussion = cd::contact_frame<D>(list_.network().normal()[c]).transpose() * r;
    return true;
}

template <int D>
void ContactDynamics<D>::accumulate(std::size_t c, const Vec<D>& percussion) {
    // P is exerted by grain i on body j: a wall receives P; a grain of a rigid body receives ±P
    // and its moment a × P about the grain's centre (a = ∓r n, the contact point's arm), which
    // BoundaryMotion::body_loads sums into the body's load.
    impulse_[c] += percussion;
    const std::size_t n = scene_.grain_count();
    const std::uint32_t i = list_.network().keys()[c].i, j = list_.body[c];
    if (j >= n) {
        wall_impulse_[j - n] += percussion;
        return;
    }
    if (grain_impulse_.empty()) {
        return;
    }
    const Vec<D>& normal = list_.network().normal()[c];
    if (in_body_[j]) {
        const Vec<D> arm = -0.5 * scene_.grains.diameter[j] * normal;
        grain_impulse_[j] += percussion;
        grain_angular_impulse_[j] += cross(arm, percussion);
    }
    if (in_body_[i]) {
        const Vec<D> arm = 0.5 * scene_.grains.diameter[i] * normal;
        grain_impulse_[i] -= percussion;
        grain_angular_impulse_[i] -= cross(arm, percussion);
    }
}

template <int D>
Vec<D> ContactDynamics<D>::cell_normal_stress(const State<D>& state) const {
    // σ_aa = (1/V) [Σ_c f_a ℓ_a + Σ_i m δv_a²] (compression positive; docs/theory/cd.md,
    // "Periodic cell"): the step's mean contact forces r/Δt with their branch vectors at x_k
    // (ℓ = (g + r_i + r_j) n, the image's offset included), and the free grains' velocities at
    // t_{k+1} relative to the cell's mean flow.
    const std::size_t n = state.size();
    Vec<D> sum = contact_stress_diagonal(
        list_, scene_, [this](std::size_t c, Vec<D>& f) { return contact_force(c, f); });
    for (std::size_t i = 0; i < n; ++i) {
        if (problem_.inverse_mass[i] > 0.0) {
            const Vec<D> dv = state.velocity[i] - state.cell.affine_velocity(state.position[i]);
            sum += scene_.grains.mass[i] * dv.cwiseProduct(dv);
        }
    }
    return sum / state.cell.length().prod();
}

template <int D>
void ContactDynamics<D>::free_boundary(const State<D>& state, double time) {
    // Velocities of the driven boundary over the step [t_k, time] with no percussion, and the
    // compliances of its slots (core/boundary.hpp, LoadResponse): an imposed axis moves with the
    // step's mean velocity (x_{k+1} − x_k)/Δt of its program, which lands it on the imposed
    // displacement; a force axis with v_free = LoadResponse::free_velocity and C = compliance(Δt).
    const std::size_t n = scene_.grain_count();
    cd::BodyProblem<D>& p = problem_;
    for (std::size_t b = 0; b < scene_.bodies.size(); ++b) {
        const Body<D>& body = scene_.bodies[b];
        // A constant program's mean velocity is the constant itself (no round-off of a quotient).
        Vec<D> v = body.velocity.scheduled() ? Vec<D>((body.velocity.displacement(time) -
                                                       body.velocity.displacement(state.time)) /
                                                      dt_)
                                             : body.velocity.constant;
        cd::Block<D> C = cd::Block<D>::Zero();
        for (int a = 0; a < D; ++a) {
            if (body.control[a] == AxisControl::force) {
                const LoadResponse r = body.response(a);
                v[a] = r.free_velocity(state.body_velocity[b][a], dt_);
                C(a, a) = r.compliance(dt_);
            }
        }
        if (body_moves_[b]) {
            const std::uint32_t slot = body_node_[b];
            p.v_free[slot] = v;
            p.compliance[slot - n] = C;
            slot_velocity_[slot - n] = state.body_velocity[b];
        } else {
            for (const std::uint32_t i : boundary_.grains_of(b)) {
                p.v_free[i] = v;
            }
        }
    }
    for (std::size_t w = 0; w < scene_.walls.size(); ++w) {
        if (!wall_moves_[w]) {
            continue;
        }
        const Wall<D>& wall = scene_.walls[w];
        const LoadResponse r = wall.response();
        const std::uint32_t slot = wall_node_[w];
        const double vn = state.wall_velocity[w].dot(wall.normal);
        p.v_free[slot] =
            boundary_.imposed_wall_velocity(w) + r.free_velocity(vn, dt_) * wall.normal;
        p.compliance[slot - n] = r.compliance(dt_) * wall.normal * wall.normal.transpose();
        slot_velocity_[slot - n] = state.wall_velocity[w];
    }
}

template <int D>
void ContactDynamics<D>::move_boundary(State<D>& state, double time, double& max2) {
    // θ-scheme on the force axes, x_{k+1} = x_k + Δt((1 − θ) v_k + θ v_{k+1}) with v_{k+1} the
    // slot's velocity after the solve; imposed axes on their program exactly. A body's grains
    // are at x_i(0) + its displacement, wrapped by their image counters.
    const cd::BodyProblem<D>& p = problem_;
    for (std::size_t b = 0; b < scene_.bodies.size(); ++b) {
        const Body<D>& body = scene_.bodies[b];
        Vec<D>& x = state.body_displacement[b];
        Vec<D>& v = state.body_velocity[b];
        const Vec<D> imposed_x = boundary_.imposed_body_displacement(b, time);
        const Vec<D> imposed_v = boundary_.imposed_body_velocity(b, time);
        const std::span<const std::uint32_t> grains = boundary_.grains_of(b);
        for (int a = 0; a < D; ++a) {
            if (body.control[a] == AxisControl::velocity) {
                x[a] = imposed_x[a];
                v[a] = imposed_v[a];
            } else {
                const double v_next = p.v[body_node_[b]][a];
                x[a] += dt_ * ((1.0 - theta_) * v[a] + theta_ * v_next);
                v[a] = v_next;
            }
        }
        for (const std::uint32_t i : grains) {
            state.position[i] = scene_.initial.position[i] + x - scene_.box.offset(state.image[i]);
            state.velocity[i] = v;
            state.angular_velocity[i] = zero_spin<D>();
            max2 = std::max(max2, (state.position[i] - list_.reference()[i]).squaredNorm());
        }
    }
    for (std::size_t w = 0; w < scene_.walls.size(); ++w) {
        const Wall<D>& wall = scene_.walls[w];
        if (!wall_moves_[w]) {
            state.wall_point[w] = boundary_.imposed_wall_point(w, time);
            continue;
        }
        const double vn = state.wall_velocity[w].dot(wall.normal);
        const double vn_next = p.v[wall_node_[w]].dot(wall.normal);
        wall_shift_[w] += dt_ * ((1.0 - theta_) * vn + theta_ * vn_next);
        state.wall_point[w] = boundary_.imposed_wall_point(w, time) + wall_shift_[w] * wall.normal;
        state.wall_velocity[w] = boundary_.imposed_wall_velocity(w) + vn_next * wall.normal;
    }
}

template <int D>
void ContactDynamics<D>::boundary_loads(State<D>& state) {
    // Loads over the interval: a wall's is the impulse its contacts exchanged divided by the
    // time stepped, a body's the sum over its grains of the net impulse they received, with its
    // moments (accumulate), divided likewise (BoundaryMotion::body_loads). With no step, none.
    const double scale = interval_time_ > 0.0 ? 1.0 / interval_time_ : 0.0;
    for (std::size_t w = 0; w < state.wall_force.size(); ++w) {
        state.wall_force[w] = scale * wall_impulse_[w];
    }
    if (scene_.bodies.empty()) {
        return;
    }
    grain_force_.resize(grain_impulse_.size());
    grain_torque_.resize(grain_impulse_.size());
    for (std::size_t b = 0; b < scene_.bodies.size(); ++b) {
        for (const std::uint32_t i : boundary_.grains_of(b)) {
            grain_force_[i] = scale * grain_impulse_[i];
            grain_torque_[i] = scale * grain_angular_impulse_[i];
        }
    }
    boundary_.body_loads(grain_force_, grain_torque_, state);
}

template <int D>
void ContactDynamics<D>::assemble(const State<D>& state) {
    const std::size_t n = state.size();
    const std::size_t m = list_.size();
    const std::span<const ContactKey> keys = list_.network().keys();
    const double e_n = scene_.law.restitution, e_t = scene_.law.tangential_restitution;
    Vec<D> scale, restitution;
    scale.setConstant(1.0 / (1.0 + e_t));
    scale[0] = 1.0 / (1.0 + e_n);
    restitution.setConstant(e_t);
    restitution[0] = e_n;

    cd::BodyProblem<D>& p = problem_;
    constexpr std::uint32_t no_body = cd::BodyProblem<D>::no_body;
    for (auto* a : {&p.i, &p.j}) {
        a->clear();
    }
    for (auto* a : {&p.arm_i, &p.arm_j, &p.wall_velocity, &p.scale, &p.constant_term, &p.free}) {
        a->clear();
    }
    p.frame.clear();
    p.delassus.clear();
    p.mu.clear();
    candidate_.clear();
    active_.assign(m, -1);

    // Pass 1: the geometry at x_k (core/contact_geometry.hpp), and the cohesive attractions
    // F_0 Δt into the free velocities (whether or not the contact closes: the solver's unknown is
    // then r_N + F_0 Δt).
    measure_contact_geometry(list_, scene_, state, [&](std::uint32_t i) {
        return GrainSphere<D>{state.position[i], 0.5 * scene_.grains.diameter[i]};
    });
    const std::span<const Vec<D>> normals = list_.network().normal();
    const std::span<const double> gaps = list_.network().gap();
    for (std::size_t c = 0; c < m && cohesion_range_ > 0.0; ++c) {
        const std::uint32_t i = keys[c].i, j = list_.body[c];
        const double ri = 0.5 * scene_.grains.diameter[i];
        if (gaps[c] < cohesion_range_) {
            const Vec<D> P = -cohesion_percussion_ * normals[c];
            const std::uint32_t a = node_[i];
            if (a < n) {
                p.v_free[i] -= p.inverse_mass[i] * P;
                p.w_free[i] -= p.inverse_inertia[i] * cross(Vec<D>(ri * normals[c]), P);
            } else if (a != no_body) {
                p.v_free[a] -= p.compliance[a - n] * P;
            }
            const std::uint32_t b = j < n ? node_[j] : wall_node_[j - n];
            if (b < n) {
                const double rj = 0.5 * scene_.grains.diameter[j];
                p.v_free[j] += p.inverse_mass[j] * P;
                p.w_free[j] += p.inverse_inertia[j] * cross(Vec<D>(-rj * normals[c]), P);
            } else if (b != no_body) {
                p.v_free[b] += p.compliance[b - n] * P;
            }
        }
    }
    // Pass 2: the contacts whose gap closes within the step, predicted with the θ-weighted free
    // motion g + Δt u_N((1 − θ) v_k + θ v_free) ≤ 0, and their problem.
    auto point = [](const Vec<D>& v, const Spin<D>& w, const Vec<D>& arm) {
        return Vec<D>(v + cross(w, arm));
    };
    // The velocities of a contact's end at t_k and with no percussion: a grain's point, a
    // slot's translation, an imposed wall's velocity.
    auto ends = [&](std::uint32_t grain, std::uint32_t node, const Vec<D>& arm, Vec<D>& now,
                    Vec<D>& free) {
        if (node >= n && node != no_body) {
            now = slot_velocity_[node - n];
            free = p.v_free[node];
        } else {
            now = point(state.velocity[grain], state.angular_velocity[grain], arm);
            free = point(p.v_free[grain], p.w_free[grain], arm);
        }
    };
    // A moving cell adds its images' velocity jumps (chosen once per step, not per contact).
    auto activate = [&]<bool Moving>() {
        for (std::size_t c = 0; c < m; ++c) {
            const std::uint32_t i = keys[c].i, j = list_.body[c];
            const bool wall = j >= n;
            const Vec<D>& normal = normals[c];
            const Vec<D> arm_i = 0.5 * scene_.grains.diameter[i] * normal;
            const Vec<D> arm_j =
                wall ? Vec<D>(Vec<D>::Zero()) : Vec<D>(-0.5 * scene_.grains.diameter[j] * normal);
            // Problem bodies: a grain, a slot of the driven boundary, or no_body (wall-like).
            const std::uint32_t a = node_[i], b = wall ? wall_node_[j - n] : node_[j];
            Vec<D> vi_now, vi_free, vj_now, vj_free;
            ends(i, a, arm_i, vi_now, vi_free);
            if (wall && b == no_body) {
                vj_now = vj_free = scene_.walls[j - n].velocity;
            } else {
                ends(j, b, arm_j, vj_now, vj_free);
            }
            // The image of body j moves at v_j + J (J = jump(s), zero for a wall's contact).
            [[maybe_unused]] Vec<D> jump;
            if constexpr (Moving) {
                jump = list_.velocity_jump[list_.shift[c]];
                vj_now += jump;
                vj_free += jump;
            }
            const Vec<D> approach = (1 - theta_) * (vj_now - vi_now) + theta_ * (vj_free - vi_free);
            // Grains exactly in contact with equal free velocities have a predicted gap of
            // round-off size, either sign: the contact must carry its load, so the test has a
            // tolerance far below any physical gap.
            const double tolerance = activation_tolerance * scene_.grains.diameter[i];
            if (!(gaps[c] + dt_ * normal.dot(approach) <= tolerance)) {
                continue;
            }
            active_[c] = static_cast<std::int32_t>(p.i.size());
            candidate_.push_back(static_cast<std::uint32_t>(c));
            const cd::Block<D> frame = cd::contact_frame<D>(normal);
            // A contact whose first grain belongs to a rigid body is turned round
            // (body_problem.hpp): the problem's first body is then always a grain, its second the
            // boundary.
            const bool turned = a != i;
            p.i.push_back(turned ? j : i);
            p.j.push_back(turned ? a : b);
            p.frame.push_back(turned ? cd::Block<D>(-frame) : frame);
            p.arm_i.push_back(turned ? arm_j : arm_i);
            p.arm_j.push_back(turned ? arm_i : arm_j);
            // The wall-like end moves with its velocity over the step (constant for a wall).
            const bool wall_like = (turned ? a : b) == no_body;
            p.wall_velocity.push_back(wall_like ? (turned ? vi_free : vj_free)
                                                : Vec<D>(Vec<D>::Zero()));
            p.scale.push_back(scale);
            Vec<D> constant = restitution.cwiseProduct(frame * (vj_now - vi_now));
            if constexpr (Moving) {
                constant += frame * jump;
            }
            p.constant_term.push_back(constant);
            p.mu.push_back(scene_.law.friction);
        }
    };
    if (list_.moving_cell) {
        activate.template operator()<true>();
    } else {
        activate.template operator()<false>();
    }
    // Law-form blocks and free velocities, now that every cohesive attraction is in v_free.
    p.v = p.v_free;
    p.w = p.w_free;
    const std::size_t active = p.i.size();
    p.delassus.resize(active);
    p.delassus_inverse.resize(active);
    p.free.resize(active);
    r_.resize(active);
    for (std::size_t k = 0; k < active; ++k) {
        const std::uint32_t c = static_cast<std::uint32_t>(k);
        p.delassus[k] = p.scale[k].asDiagonal() * p.contact_delassus(c);
        p.delassus_inverse[k] = p.delassus[k].inverse();
        p.free[k] = p.velocity(c);
        r_[k] = percussion_[candidate_[k]];
    }
}

template <int D>
void ContactDynamics<D>::solve() {
    // Components of the active contacts, each solved on its own: walls and bodies of imposed
    // motion do not join them, a body with a force axis or a load-controlled wall joins all its
    // contacts (its slot couples them).
    mask_.resize(active_.size());
    for (std::size_t c = 0; c < active_.size(); ++c) {
        mask_[c] = active_[c] >= 0;
    }
    ComponentCoupling coupling;
    if (boundary_.bodies() > 0) {
        coupling.grain_body = scene_.grains.body;
        coupling.body_moves = body_moves_;
    }
    if (boundary_.any_load_control()) {
        coupling.wall_moves = wall_moves_;
    }
    ContactComponents& components = components_;
    find_components(list_.network(), components, mask_, coupling);
    component_first_.assign(1, 0);
    component_contacts_.clear();
    for (std::size_t k = 0; k < components.count(); ++k) {
        const auto contacts = components.contacts_of(k);
        if (contacts.empty()) {
            continue;
        }
        for (const std::uint32_t c : contacts) {
            component_contacts_.push_back(static_cast<std::uint32_t>(active_[c]));
        }
        component_first_.push_back(static_cast<std::uint32_t>(component_contacts_.size()));
    }
    const std::size_t count = component_first_.size() - 1;
    std::vector<cd::SolverStats> stats(count);
    std::span<Vec<D>> r(r_);
#pragma omp parallel for schedule(dynamic) if (count > 1)
    for (std::size_t k = 0; k < count; ++k) {
        const std::span<const std::uint32_t> contacts(
            component_contacts_.data() + component_first_[k],
            component_first_[k + 1] - component_first_[k]);
        if (settings_.kind == cd::SolverKind::apgd) {
            stats[k] = cd::apgd<D>(problem_, contacts, r, settings_,
                                   workspaces_[static_cast<std::size_t>(omp_get_thread_num())]);
        } else {
            stats[k] = cd::nsgs<D>(problem_, contacts, r, settings_);
        }
    }
    last_ = cd::SolverStats{};
    last_.converged = true;
    for (const cd::SolverStats& s : stats) {
        last_.iterations = std::max(last_.iterations, s.iterations);
        last_.residual = std::max(last_.residual, s.residual);
        last_.converged = last_.converged && s.converged;
        last_.contact_updates += s.contact_updates;
    }
    interval_iterations_ += static_cast<std::uint64_t>(last_.iterations);
    interval_max_iterations_ = std::max(interval_max_iterations_, last_.iterations);
    interval_worst_residual_ = std::max(interval_worst_residual_, last_.residual);
    worst_residual_ = std::max(worst_residual_, last_.residual);
    if (!last_.converged) {
        ++interval_unconverged_;
        ++unconverged_steps_;
        if (scene_.cd.fail_on_max_iterations) {
            throw RunFailure("cd: the " + scene_.cd.solver +
                             " solver did not reach the tolerance " +
                             six_digits(settings_.tolerance) + " at step " + std::to_string(step_) +
                             " (residual " + six_digits(last_.residual) + " after " +
                             std::to_string(last_.iterations) + " iterations)");
        }
    }
}

template class ContactDynamics<2>;
template class ContactDynamics<3>;

} // namespace grains
