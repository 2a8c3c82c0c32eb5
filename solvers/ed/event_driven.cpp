#include "solvers/ed/event_driven.hpp"

#include "core/boundary_motion.hpp"
#include "core/errors.hpp"
#include "core/initial_overlaps.hpp"
#include "core/observables.hpp"

namespace grains {

template <int D>
EventDriven<D>::EventDriven(const Scene<D>& scene)
    : scene_(scene), model_(make_ed_model(scene)), engine_(scene, model_) {
    if (scene.cell.moving()) {
        throw SceneError("ed: a moving [cell] (strain rates, stress axes, Lees–Edwards shear) is "
                         "not run by ed in this build");
    }
    if (!scene.bodies.empty() || BoundaryMotion<D>(scene).any_load_control()) {
        throw SceneError("ed: rigid bodies ([[body]]) and load-controlled walls are not run by "
                         "ed in this build");
    }
    if (scene.box.defined) {
        volume_ = 1.0;
        for (int a = 0; a < D; ++a) {
            volume_ *= scene.box.upper[a] - scene.box.lower[a];
        }
    }
}

template <int D>
std::string EventDriven<D>::cannot_run_reason() const {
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
    return {"events",
            "collisions",
            "wall_collisions",
            "tc_elastic_collisions",
            "collisions_per_grain",
            "pressure",
            "dissipated_energy",
            "boundary_work",
            "energy_balance"};
}

template <int D>
void EventDriven<D>::start(State<D>& state) {
    engine_.set_progress([this](double t) { this->report_progress(t); });
    engine_.set_stop(this->stop_flag());
    engine_.start();
    engine_.synchronise(0.0, state);
    state_ = &state;
    interval_start_ = 0.0;
    interval_ = 0.0;
    pressure_ = std::numeric_limits<double>::quiet_NaN();
}

template <int D>
void EventDriven<D>::close_interval(double t) {
    // P = [ (1/Δt) ∫ Σ m v² dt + (1/Δt) Σ ℓ·P_j ] / (D V): kinetic and collisional virial parts,
    // time averages over the interval (docs/theory/ed.md, "Pressure").
    interval_ = t - interval_start_;
    if (interval_ > 0.0) {
        const double kinetic = 2.0 * engine_.kinetic_integral(t);
        pressure_ = (kinetic + engine_.virial_sum()) / (interval_ * D * volume_);
    } else {
        pressure_ = std::numeric_limits<double>::quiet_NaN();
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
        throw RunFailure(failure.what(), /*state_valid=*/true);
    }
    if (engine_.stopped()) {
        // Interrupted: every event up to time() is taken, so the state there is consistent.
        const double t = engine_.time();
        engine_.synchronise(t, state);
        close_interval(t);
        interval_start_ = t;
        return;
    }
    engine_.synchronise(until, state);
    close_interval(until);
    interval_start_ = until;
}

template <int D>
void EventDriven<D>::series_values(std::span<double> out) const {
    const ed::EdCounts& c = engine_.counts();
    std::size_t free = 0;
    for (std::uint8_t f : scene_.grains.fixed) {
        free += f == 0;
    }
    double mechanical = 0.0;
    if (state_ != nullptr) {
        std::vector<double> common(common_series_names<D>().size());
        common_series_values<D>(scene_, *state_, common);
        mechanical = common[0] + common[3]; // kinetic + gravitational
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
