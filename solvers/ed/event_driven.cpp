#include "solvers/ed/event_driven.hpp"

#include "core/boundary_motion.hpp"
#include "core/errors.hpp"
#include "core/initial_overlaps.hpp"

namespace grains {

template <int D>
EventDriven<D>::EventDriven(const Scene<D>& scene)
    : scene_(scene), model_(make_ed_model(scene)), engine_(scene, model_) {
    // A stress-controlled cell needs a stress at every instant, which hard grains have only as
    // a time average of impulses; a strain rate changes the volume, and ed is exact only at
    // constant volume (its cells, offsets and collision times are those of a fixed box). The
    // Lees–Edwards shear keeps the volume: ed runs it (docs/theory/ed.md, "Lees–Edwards shear").
    const std::string refused = cell_refusal(scene);
    if (!refused.empty()) {
        throw SceneError(refused);
    }
    // A stage goes on from the method's history (core/run_loop.hpp), and ed keeps its event
    // calendar and collision counters in none: a stage would restart them, not continue them.
    if (!scene.stages.empty()) {
        throw SceneError("ed does not run scenes with [[stage]] tables (its event calendar is "
                         "not carried from one stage to the next): use md or cd, or run each "
                         "stage as its own run");
    }
    // The engine's constructor refuses what ed does not run (servo axes, rough collisions with a
    // partly massive body).
    if (scene.box.defined) {
        // The cell's volume with a [cell] (its box: ed runs constant-volume cells only).
        volume_ = 1.0;
        for (int a = 0; a < D; ++a) {
            volume_ *= scene.box.upper[a] - scene.box.lower[a];
        }
    }
}

template <int D>
std::string EventDriven<D>::cell_refusal(const Scene<D>& scene) {
    if (!scene.cell.defined) {
        return {};
    }
    if (scene.cell.any_stress_axis()) {
        return "ed: a [cell] stress axis follows an instantaneous stress, which hard grains do "
               "not have (their stress is a time average of impulses): use md or cd";
    }
    if (scene.cell.strain_rate != Vec<D>::Zero()) {
        return "ed: a [cell] strain rate changes the volume, and ed is exact only at constant "
               "volume (its cells, image offsets and collision times are those of a fixed "
               "cell; the Lees–Edwards shear_rate keeps the volume and runs): use md";
    }
    return {};
}

template <int D>
std::string EventDriven<D>::cannot_run_reason() const {
    if (std::string refused = cell_refusal(scene_); !refused.empty()) {
        return refused;
    }
    const bool inelastic = scene_.law.restitution < 1.0 && model_.tc <= 0.0;
    if (!inelastic || !(scene_.gravity.squaredNorm() > 0.0) || scene_.grain_count() == 0) {
        return {};
    }
    // Touching: surfaces closer than the round-off tolerance of an overlap, on either side.
    const InitialOverlaps touching = find_initial_overlaps(scene_, 0, -overlap_tolerance);
    if (touching.count == 0) {
        return {};
    }
    return "ed: " + std::to_string(touching.count) +
           " contacts at t = 0 under gravity with e_N < 1: rigid grains resting in lasting "
           "contact collide infinitely often in finite time (inelastic collapse); use md or cd, "
           "or the TC model ([ed] tc > 0)";
}

template <int D>
std::vector<std::string> EventDriven<D>::series_names() const {
    std::vector<std::string> names{"events",
                                   "collisions",
                                   "wall_collisions",
                                   "tc_elastic_collisions",
                                   "collisions_per_grain",
                                   "virial_pressure",
                                   "dissipated_energy",
                                   "boundary_work",
                                   "energy_balance"};
    if (scene_.cell.defined) {
        names.push_back("virial_shear_stress_xy");
    }
    return names;
}

template <int D>
void EventDriven<D>::start(State<D>& state) {
    engine_.set_progress([this](double t) { this->report_progress(t); });
    engine_.set_stop(this->stop_flag());
    // The boundary's state (its cell, wall and body arrays) before the engine's own. The engine
    // flies from the scene's initial state and adds the cell's initial mean flow itself, bit for
    // bit as BoundaryMotion::start does here.
    BoundaryMotion<D>(scene_).start(state);
    engine_.start();
    engine_.synchronise(0.0, state);
    state_ = &state;
    interval_start_ = 0.0;
    interval_ = 0.0;
    pressure_ = std::numeric_limits<double>::quiet_NaN();
    shear_stress_ = std::numeric_limits<double>::quiet_NaN();
}

template <int D>
void EventDriven<D>::close_interval(double t) {
    // P = [ (1/Δt) ∫ Σ m v² dt + (1/Δt) Σ ℓ·P_j ] / (D V): kinetic and collisional virial parts,
    // time averages over the interval (docs/theory/ed.md, "Pressure").
    // Under shear the kinetic part is that of the peculiar velocities v − u(x) (the mean flow
    // carries no pressure), and σ_xy = [∫ Σ m δv_0 δv_1 dt + Σ ℓ_1 P_0] / (Δt V)
    // (docs/theory/ed.md, "Lees–Edwards shear").
    interval_ = t - interval_start_;
    if (interval_ > 0.0) {
        const double kinetic = 2.0 * (engine_.sheared() ? engine_.peculiar_kinetic_integral(t)
                                                        : engine_.kinetic_integral(t));
        pressure_ = (kinetic + engine_.virial_sum()) / (interval_ * D * volume_);
        if (scene_.cell.defined) {
            shear_stress_ = (engine_.shear_kinetic_integral(t) + engine_.shear_virial_sum()) /
                            (interval_ * volume_);
        }
    } else {
        pressure_ = std::numeric_limits<double>::quiet_NaN();
        shear_stress_ = std::numeric_limits<double>::quiet_NaN();
    }
}

template <int D>
void EventDriven<D>::write_loads(State<D>& state) const {
    // Loads of hard grains: the momentum given to each wall and body over the interval divided
    // by its length (core/state.hpp); zero for an empty interval.
    const double per_time = interval_ > 0.0 ? 1.0 / interval_ : 0.0;
    for (std::size_t w = 0; w < scene_.walls.size(); ++w) {
        state.wall_force[w] = per_time * engine_.wall_impulse(w);
    }
    for (std::size_t b = 0; b < scene_.bodies.size(); ++b) {
        state.body_force[b] = per_time * engine_.body_impulse(b);
        state.body_torque[b] = per_time * engine_.body_angular_impulse(b);
    }
}

template <int D>
void EventDriven<D>::advance(State<D>& state, double until) {
    state_ = &state;
    engine_.reset_interval(interval_start_, state);
    try {
        engine_.run_until(until);
    } catch (const RunFailure& failure) {
        const double t = engine_.time();
        engine_.synchronise(t, state);
        close_interval(t);
        write_loads(state);
        throw RunFailure(failure.what(), /*state_valid=*/true);
    }
    if (engine_.stopped()) {
        // Interrupted: every event up to time() is taken, so the state there is consistent.
        const double t = engine_.time();
        engine_.synchronise(t, state);
        close_interval(t);
        write_loads(state);
        interval_start_ = t;
        return;
    }
    engine_.synchronise(until, state);
    close_interval(until);
    write_loads(state);
    interval_start_ = until;
}

template <int D>
void EventDriven<D>::series_values(std::span<double> out) const {
    const ed::EdCounts& c = engine_.counts();
    // E_k + E_g of the grains that respond to collisions: the grains of imposed motion (fixed,
    // or in a body) are the boundary, whose work on the others is 𝒲.
    std::size_t free = 0;
    double mechanical = 0.0;
    const Vec<D> L = scene_.box.length();
    for (std::size_t i = 0; i < scene_.grain_count(); ++i) {
        if (scene_.boundary_grain(i)) {
            continue;
        }
        ++free;
        if (state_ == nullptr) {
            continue;
        }
        const double m = scene_.grains.mass[i];
        Vec<D> x = state_->position[i];
        for (int a = 0; a < D; ++a) {
            if (scene_.box.periodic[a]) {
                x[a] += static_cast<double>(state_->image[i][a]) * L[a];
            }
        }
        mechanical += 0.5 * m * state_->velocity[i].squaredNorm() +
                      0.5 * scene_.grains.inertia[i] * squared_norm(state_->angular_velocity[i]) -
                      m * scene_.gravity.dot(x);
    }
    out[0] = static_cast<double>(c.events);
    out[1] = static_cast<double>(c.collisions);
    out[2] = static_cast<double>(c.wall_collisions);
    out[3] = static_cast<double>(c.tc_elastic);
    out[4] = free > 0 ? static_cast<double>(c.grain_collisions) / static_cast<double>(free) : 0.0;
    out[5] = pressure_;
    out[6] = engine_.dissipated_energy();
    out[7] = engine_.boundary_work();
    out[8] = mechanical + engine_.dissipated_energy() - engine_.boundary_work();
    if (scene_.cell.defined) {
        out[9] = shear_stress_;
    }
}

template <int D>
void EventDriven<D>::contacts(const State<D>& state, FrameContacts<D>& out) const {
    (void)state;
    out.clear();
    const double per_time = interval_ > 0.0 ? 1.0 / interval_ : 0.0;
    engine_.for_each_record([&](const ed::CollisionRecord<D>& r) {
        out.i.push_back(r.i);
        out.j.push_back(r.j);
        out.shift.push_back(r.shift);
        out.normal.push_back(r.normal);
        out.force.push_back(per_time * r.impulse);
        out.status.push_back(r.sliding ? 2 : 1);
    });
    out.complete = engine_.records_complete();
    out.interval_mean = true;
}

template <int D>
void EventDriven<D>::grain_counts(FrameGrainCounts& out) const {
    out.resize(1);
    out[0].name = "collisions";
    out[0].values.resize(scene_.grain_count());
    for (std::size_t g = 0; g < out[0].values.size(); ++g) {
        out[0].values[g] = engine_.collisions_of(g);
    }
}

template class EventDriven<2>;
template class EventDriven<3>;

} // namespace grains
