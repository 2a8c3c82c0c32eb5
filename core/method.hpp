#pragma once
// Method<D>: what md, cd, ed (and the free-flight reference) implement, so that one driver
// (core/run_loop.hpp) runs any of them on the same scene with the same outputs.
//
// A method is built from a `const Scene<D>&` that it keeps a reference to, reads only what its
// model uses, and says what it ignores (ignored_inputs). The driver calls
//     start(state)                 once, before the first frame (contact detection at t = 0…)
//     advance(state, until)        repeatedly, to each output instant
//     series_values(), contacts(), grain_counts()  after each advance, for the series row and
//                                  the frame
// advance() may end at a time slightly before `until` when the method steps on a fixed grid
// (it never steps past `until`): the frame records state.time, not the requested instant.
//
// Continuation (`from = "run.h5"`, docs/scene-file.md): instead of start(state), the driver calls
//     restore(state, history)      with the state of a frame and the history the same method
//                                  wrote with it (history(), after start() or an advance())
// after which advance() takes the same steps, bit for bit, as the method that wrote the frame.
// A method that keeps nothing between steps beyond the state may restore from the state alone;
// the default refuses (SceneError naming the method).
//
// Interruption: a method checks stop_requested() at every step (or every few hundred events)
// and, once it is set, returns from advance() early with `state` consistent at the time it
// reached (state.time < until); the driver writes that state as a last frame.
//
// Failure: a run that diverges throws RunFailure (core/errors.hpp). If the method could put
// `state` back to its last good state before throwing, it says so (RunFailure::state_valid) and
// the driver writes that state as a last frame.
#include "core/frame_contacts.hpp"
#include "core/frame_grain_counts.hpp"
#include "core/method_history.hpp"
#include "core/scene.hpp"
#include "core/state.hpp"

#include <atomic>
#include <chrono>
#include <functional>
#include <span>
#include <string>
#include <vector>

namespace grains {

template <int D>
class Method {
  public:
    virtual ~Method() = default;

    virtual std::string name() const = 0;
    // Inputs of the scene the method's model does not use, one line each, for the user.
    virtual std::vector<std::string> ignored_inputs() const { return {}; }
    // Why the method cannot run its scene although the scene is well formed — a limit of the
    // method's physics known before running (an event-driven method and grains resting in lasting
    // contact, say); empty when none is known. Scenes a method refuses outright throw SceneError
    // from its constructor instead. `grains compare` lists the reason in place of a run.
    virtual std::string cannot_run_reason() const { return {}; }
    // Names of the method's own series (contacts, solver_iterations…), fixed for the run.
    virtual std::vector<std::string> series_names() const { return {}; }

    virtual void start(State<D>& state) { (void)state; }
    // The history that, with `state`, continues the run exactly (above); empty: none kept.
    virtual void history(const State<D>& state, MethodHistory& out) const {
        (void)state;
        out.clear();
    }
    // Takes the place of start(state) for a continued run (`from`) and at the start of a stage
    // (`[[stage]]`, with the stage's scene): `state` is the frame's (time, grains, walls,
    // bodies, cell), `history` what history() gave with it. Throws SceneError when the history
    // does not fit the scene (another method, another contact count…).
    virtual void restore(State<D>& state, const MethodHistory& history) {
        (void)state;
        (void)history;
        throw SceneError(name() + " cannot continue a run from a frame (`from`): continuation is "
                                  "implemented for md and cd");
    }
    virtual void advance(State<D>& state, double until) = 0;

    // One value per series_names() entry, at the state of the last advance().
    virtual void series_values(std::span<double> out) const { (void)out; }
    // Contacts at the state of the last advance(), for the frame.
    virtual void contacts(const State<D>& state, FrameContacts<D>& out) const {
        (void)state;
        out.clear();
    }
    // Per-grain counters at the state of the last advance(), for the frame (ed: collisions).
    virtual void grain_counts(FrameGrainCounts& out) const { out.clear(); }
    // Steps (or events) taken so far, for summaries and progress.
    virtual std::uint64_t steps() const { return 0; }
    // What the user should know at the end of a run that completed (non-converged solves…).
    virtual std::vector<std::string> warnings() const { return {}; }

    // Called by the method from time to time while advancing (cheap when unset).
    void set_progress(std::function<void(double time)> progress) {
        progress_ = std::move(progress);
    }

    // A flag set from outside the run (by a signal handler: SIGINT, SIGTERM) that asks the
    // method to stop advancing; nullptr or 0: run on.
    void set_stop(const std::atomic<int>* stop) { stop_ = stop; }

    // Samples inside the output interval, for the profiles averaged over it (core/run_loop.cpp,
    // docs/theory/measurements.md): a stepping method that supports it calls `sampler` after
    // every step s of an advance with s % every = 0 (s counted from the run's start, so that a
    // continued run samples the same steps), except the advance's last step (the run loop
    // measures that state at the output instant), with `state` holding the positions and
    // velocities of step s and contacts() reporting its contacts. every = 0 or no sampler: none.
    // md and cd sample; ed and free do not (their profiles are those of the output instants).
    void set_step_sampler(std::uint64_t every, std::function<void(const State<D>&)> sampler) {
        sample_every_ = every;
        sampler_ = std::move(sampler);
    }

  protected:
    bool stop_requested() const {
        return stop_ != nullptr && stop_->load(std::memory_order_relaxed) != 0;
    }
    const std::atomic<int>* stop_flag() const { return stop_; }
    // Whether step `step` (counted from the run's start) is one to sample (set_step_sampler).
    bool sample_due(std::uint64_t step) const {
        return sample_every_ > 0 && sampler_ && step % sample_every_ == 0;
    }
    void sample_step(const State<D>& state) const { sampler_(state); }
    void report_progress(double time) const {
        if (progress_) {
            progress_(time);
        }
    }

    // Called by a stepping method at every step: reports progress about every 0.1 s of wall
    // time, whatever a step costs (a fixed count of steps between reports is minutes when
    // steps are slow, and a run that reports nothing is indistinguishable from a hang). The
    // stride in steps between two looks at the clock adapts: doubled while reports come
    // faster than every 50 ms, halved when slower than 200 ms.
    void tick_progress(double time) {
        if (!progress_ || ++ticks_ < stride_) {
            return;
        }
        ticks_ = 0;
        const auto now = std::chrono::steady_clock::now();
        const double since = std::chrono::duration<double>(now - last_tick_).count();
        last_tick_ = now;
        if (since < 0.05 && stride_ < (std::uint64_t{1} << 40)) {
            stride_ *= 2;
        } else if (since > 0.2 && stride_ > 1) {
            stride_ /= 2;
        }
        progress_(time);
    }

  private:
    std::function<void(double)> progress_;
    std::uint64_t ticks_ = 0;
    std::uint64_t stride_ = 1;
    std::chrono::steady_clock::time_point last_tick_ = std::chrono::steady_clock::now();
    const std::atomic<int>* stop_ = nullptr;
    std::uint64_t sample_every_ = 0;
    std::function<void(const State<D>&)> sampler_;
};

} // namespace grains
