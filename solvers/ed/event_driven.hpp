#pragma once
// ed: event-driven hard grains, `--method ed` (PHYSICS.md §2, docs/theory/ed.md).
//
// Rigid disks or spheres in exact free flight (straight lines, or parabolas under gravity)
// between instantaneous binary collisions with e_N, e_T and μ (Walton's model); walls and fixed
// grains are bodies of infinite mass in imposed motion, rigid bodies of glued grains follow their
// imposed (constant or piecewise-linear) velocity or fly as a mass under F_ext on their force
// axes, and a massive load-controlled wall flies a parabola under P A/M between collisions
// (docs/theory/ed.md, "Driven boundaries"). The engine
// (solvers/ed/ed_engine.hpp) takes the events in time order; this class is its Method face: output
// instants, series, frames and failures.
//
// Series (docs/theory/ed.md, "Series"): events (taken from the calendar, cumulated), collisions
// (grain–grain) and wall_collisions (cumulated), tc_elastic_collisions, collisions_per_grain (the
// mean over free grains of their collisions so far), pressure (kinetic + collisional virial over
// the last output interval), dissipated_energy, boundary_work and energy_balance
// (E_k + E_g + 𝒟 − 𝒲, constant to round-off); with a [cell], virial_shear_stress_xy (σ_xy over the
// last output interval, kinetic from the peculiar velocities + collisional).
//
// Frames: the grains at the output instant. Contacts are instantaneous, so a frame's contacts are
// the collisions of the interval that ends at it (the last [ed] frame_collisions of them), each
// with force = impulse / Δt_interval: summed over a complete interval, Σ ℓ ⊗ force / V is the
// collisional stress of that interval. status is 1 (sticking branch) or 2 (sliding). Each frame
// also holds `collisions`, the grain–grain and grain–wall collisions of each grain since the
// start (uint32; 0 for fixed grains and the grains of bodies).
//
// Loads (State::wall_force, body_force, body_torque): the momentum the grains gave each wall and
// body over the last output interval divided by its length.
//
// Failure: the engine's RunFailure (inelastic collapse, missed collision, watchdog) is passed on
// with the state synchronised at the failing event's time, which the driver writes as a last
// frame.
#include "core/method.hpp"
#include "solvers/ed/ed_engine.hpp"
#include "solvers/ed/ed_model.hpp"

namespace grains {

template <int D>
class EventDriven final : public Method<D> {
  public:
    explicit EventDriven(const Scene<D>& scene);

    std::string name() const override { return "ed"; }
    std::vector<std::string> ignored_inputs() const override { return model_.ignored; }
    // Grains touching each other or a wall at t = 0 under gravity, with e_N < 1 and the TC model
    // off: rigid grains at rest in contact collide infinitely often in no time (inelastic
    // collapse), which ed detects and stops on; the scene is one for md or cd.
    std::string cannot_run_reason() const override;
    std::vector<std::string> series_names() const override;

    void start(State<D>& state) override;
    void advance(State<D>& state, double until) override;
    void series_values(std::span<double> out) const override;
    void contacts(const State<D>& state, FrameContacts<D>& out) const override;
    void grain_counts(FrameGrainCounts& out) const override;
    std::uint64_t steps() const override { return engine_.counts().events; }

    const EdModel<D>& model() const { return model_; }
    const ed::EdEngine<D>& engine() const { return engine_; }

    // Why ed cannot run the scene's [cell] (stress axes, strain rates), or empty.
    static std::string cell_refusal(const Scene<D>& scene);

  private:
    void close_interval(double t);
    void write_loads(State<D>& state) const;

    const Scene<D>& scene_;
    EdModel<D> model_;
    ed::EdEngine<D> engine_;
    const State<D>* state_ = nullptr; // the state of the last advance, for series_values
    double interval_start_ = 0.0;
    double interval_ = 0.0;                                          // length of the last interval
    double pressure_ = std::numeric_limits<double>::quiet_NaN();     // over the last interval
    double shear_stress_ = std::numeric_limits<double>::quiet_NaN(); // σ_xy, likewise
    double volume_ = std::numeric_limits<double>::quiet_NaN();
};

extern template class EventDriven<2>;
extern template class EventDriven<3>;

} // namespace grains
