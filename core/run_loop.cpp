#include "core/run_loop.hpp"

#include "core/boundary_motion.hpp"
#include "core/continuation.hpp"
#include "core/errors.hpp"
#include "core/measurements.hpp"
#include "core/number_text.hpp"
#include "core/observables.hpp"
#include "core/run_writer.hpp"
#include "core/scene_stages.hpp"

#include <chrono>
#include <cmath>
#include <limits>
#include <memory>

namespace grains {

double RunSummary::last(const std::string& series) const {
    for (std::size_t k = 0; k < series_names.size() && k < last_row.size(); ++k) {
        if (series_names[k] == series) {
            return last_row[k];
        }
    }
    return std::numeric_limits<double>::quiet_NaN();
}

std::vector<double> output_times(double duration, double interval) {
    const auto count = static_cast<std::size_t>(output_instant_count(duration, interval));
    std::vector<double> times(count);
    for (std::size_t k = 0; k < count; ++k) {
        times[k] = output_instant(k, duration, interval);
    }
    return times;
}

namespace {

template <int D>
bool finite_spin(const Spin<D>& w) {
    if constexpr (D == 2) {
        return std::isfinite(w);
    } else {
        return w.allFinite();
    }
}

template <int D>
bool finite_orientation(const Orientation<D>& q) {
    if constexpr (D == 2) {
        return std::isfinite(q);
    } else {
        return q.coeffs().allFinite();
    }
}

// Every method's state is checked at every output instant, so that no method can end
// "completed" with NaN or ∞ in its last frame; md also checks at every step (its own
// diagnostic), the others rely on this one.
template <int D>
void check_finite(const State<D>& state, const std::string& method, double last_good) {
    for (std::size_t i = 0; i < state.size(); ++i) {
        const bool ok = state.position[i].allFinite() && state.velocity[i].allFinite() &&
                        finite_spin<D>(state.angular_velocity[i]) &&
                        finite_orientation<D>(state.orientation[i]);
        if (!ok) {
            throw RunFailure(
                method + " diverged: grain " + std::to_string(i) +
                " has a non-finite position, velocity or spin at t = " + six_digits(state.time) +
                " (the last good frame is t = " + six_digits(last_good) + ")");
        }
    }
}

// What the run goes on under from one instant on: stage 0 is the scene itself, with the
// caller's method.
template <int D>
struct Phase {
    const Scene<D>* scene = nullptr;
    Method<D>* method = nullptr;
    std::unique_ptr<Method<D>> owned; // a later stage's method
    std::unique_ptr<BoundaryMotion<D>> boundary;
    std::unique_ptr<Measurements<D>> measurements;
    std::size_t first_instant = 0;
};

void check_same_series(std::size_t k, const std::vector<std::string>& before,
                       const std::vector<std::string>& after) {
    for (std::size_t i = 0; i < std::max(before.size(), after.size()); ++i) {
        const std::string a = i < before.size() ? before[i] : "(none)";
        const std::string b = i < after.size() ? after[i] : "(none)";
        if (a != b) {
            throw SceneError("[[stage]] " + std::to_string(k) + ": the stage's series " + b +
                             " takes the place of " + a +
                             " (a run file keeps the same series in every stage)");
        }
    }
}

// Every stage's method, boundary and measurements, built before the run starts so that a stage
// its method refuses, or one that changes the series, leaves no file behind.
template <int D>
std::vector<Phase<D>> make_phases(const Scene<D>& scene, Method<D>& method,
                                  const RunOptions& options) {
    std::vector<Phase<D>> phases(1);
    phases[0].scene = &scene;
    phases[0].method = &method;
    phases[0].boundary = std::make_unique<BoundaryMotion<D>>(scene);
    phases[0].measurements = std::make_unique<Measurements<D>>(scene);
    const MethodMaker<D>* make = nullptr;
    if constexpr (D == 2) {
        make = &options.make_method_2d;
    } else {
        make = &options.make_method_3d;
    }
    for (std::size_t k = 1; k <= scene.stages.size(); ++k) {
        const SceneStage<D>& stage = scene.stages[k - 1];
        if (!*make || !stage.scene) {
            throw SceneError("[[stage]] " + std::to_string(k) +
                             ": a staged run needs the stage's scene from the scene reader and "
                             "RunOptions::make_method");
        }
        Phase<D> phase;
        phase.scene = stage.scene.get();
        try {
            phase.owned = (*make)(*phase.scene);
        } catch (const SceneError& e) {
            throw SceneError(stage_message(k, e.what()));
        }
        phase.method = phase.owned.get();
        if (phase.method->name() != method.name()) {
            throw SceneError("[[stage]] " + std::to_string(k) + ": the stage's method is " +
                             phase.method->name() + ", the run's " + method.name());
        }
        phase.boundary = std::make_unique<BoundaryMotion<D>>(*phase.scene);
        phase.measurements = std::make_unique<Measurements<D>>(*phase.scene);
        check_same_series(k, phases[0].boundary->series_names(), phase.boundary->series_names());
        check_same_series(k, phases[0].measurements->series_names(),
                          phase.measurements->series_names());
        check_same_series(k, method.series_names(), phase.method->series_names());
        phase.first_instant = stage.instant;
        phases.push_back(std::move(phase));
    }
    return phases;
}

// The stage whose scene holds at `time`: the last that starts at or before it.
template <int D>
std::size_t phase_at(const Scene<D>& scene, double time) {
    std::size_t p = 0;
    while (p < scene.stages.size() && scene.stages[p].start <= time) {
        ++p;
    }
    return p;
}

} // namespace

template <int D>
RunResult<D> run(const Scene<D>& scene, Method<D>& method, const RunOptions& options) {
    const auto clock_start = std::chrono::steady_clock::now();
    RunResult<D> result;
    RunSummary& summary = result.summary;
    State<D>& state = result.state;
    state = scene.initial;
    state.time = 0.0;
    summary.method = method.name();
    summary.grains = scene.grain_count();
    std::vector<Phase<D>> phases = make_phases(scene, method, options);
    std::size_t phase = 0;
    // A continued run (core/continuation.hpp) starts from its frame, restored before the output
    // file is created, so that a bad `from` leaves no file behind.
    const bool continued = !scene.from.empty();
    std::size_t continued_frame = 0;
    if (continued) {
        std::error_code ignored;
        if (!options.output.empty() &&
            std::filesystem::equivalent(options.output, scene.from, ignored)) {
            throw SceneError("from = \"" + scene.from +
                             "\": the output is the file being continued; write another file");
        }
        Continuation<D> c = read_continuation<D>(scene, method.name());
        state = std::move(c.state);
        continued_frame = c.frame;
        // A frame at a stage's start is the last of the stage before: the stage is entered here
        // (restore re-anchors the boundary to the stage's drive, BoundaryMotion::resume).
        phase = phase_at(scene, state.time + 1e-9 * scene.output_interval);
        phases[phase].method->restore(state, c.history);
        summary.simulated_time = state.time;
    }

    // Series: the common observables, the boundary's (core/boundary_motion.hpp), the
    // measurements (core/measurements.hpp), the method's; the same in every stage.
    const std::vector<std::string> common = common_series_names<D>();
    const std::vector<std::string> boundary_names = phases[0].boundary->series_names();
    const std::vector<std::string> measured = phases[0].measurements->series_names();
    const std::vector<std::string> own = method.series_names();
    std::vector<std::string> names = common;
    names.insert(names.end(), boundary_names.begin(), boundary_names.end());
    names.insert(names.end(), measured.begin(), measured.end());
    names.insert(names.end(), own.begin(), own.end());
    const std::size_t measured_first = common.size() + boundary_names.size();
    const std::size_t own_first = measured_first + measured.size();
    summary.series_names = {"time"};
    summary.series_names.insert(summary.series_names.end(), names.begin(), names.end());

    std::unique_ptr<RunWriter<D>> writer;
    if (!options.output.empty()) {
        writer = std::make_unique<RunWriter<D>>(options.output, scene, method.name(), names);
        std::vector<typename RunWriter<D>::TensorSeries> tensors;
        for (const auto& t : phases[0].measurements->tensor_series()) {
            tensors.push_back({t.name, measured_first + t.first});
        }
        writer->add_tensor_series(tensors);
        if (continued) {
            writer->set_origin(scene.from, continued_frame, state.time);
        }
        if (phases[0].measurements->has_profiles()) {
            writer->add_profiles(phases[0].measurements->layer_count(),
                                 phases[0].measurements->axis());
        }
    }
    // Profiles averaged over the output interval: the states the method samples inside it,
    // with its contacts at them, add to the mean that the output instant's measure() completes.
    FrameContacts<D> sampled;
    for (Phase<D>& p : phases) {
        p.method->set_progress(options.progress);
        p.method->set_stop(options.stop);
        const std::int64_t every = p.scene->measure.profile_every;
        if (p.measurements->has_profiles() && every > 0) {
            Method<D>* sampling = p.method;
            Measurements<D>* measuring = p.measurements.get();
            sampling->set_step_sampler(static_cast<std::uint64_t>(every),
                                       [sampling, measuring, &sampled](const State<D>& s) {
                                           sampling->contacts(s, sampled);
                                           measuring->sample(s, sampled);
                                       });
        }
    }
    auto stop_value = [&] {
        return options.stop == nullptr ? 0 : options.stop->load(std::memory_order_relaxed);
    };

    std::vector<double> row(names.size());
    FrameContacts<D> contacts;
    FrameGrainCounts counts;
    MethodHistory history;
    // check: the common series must be finite too (a velocity of 1e154 is finite, its kinetic
    // energy is not); not checked when the last good state of a failed run is recorded.
    auto record = [&](bool check) {
        Method<D>& current = *phases[phase].method;
        Measurements<D>& measuring = *phases[phase].measurements;
        common_series_values<D>(*phases[phase].scene, state,
                                std::span<double>(row.data(), common.size()));
        for (std::size_t k = 0; check && k < common.size(); ++k) {
            if (!std::isfinite(row[k])) {
                throw RunFailure(
                    current.name() + " diverged: " + common[k] + " = " + six_digits(row[k]) +
                    " at t = " + six_digits(state.time) +
                    " (the last good frame is t = " + six_digits(summary.simulated_time) + ")");
            }
        }
        phases[phase].boundary->series_values(
            state, std::span<double>(row.data() + common.size(), boundary_names.size()));
        current.series_values(std::span<double>(row.data() + own_first, own.size()));
        current.contacts(state, contacts);
        measuring.measure(state, contacts,
                          std::span<double>(row.data() + measured_first, measured.size()));
        current.grain_counts(counts);
        if (writer) {
            // The history of a failed run's last state is not one its steps would continue.
            if (check) {
                current.history(state, history);
            } else {
                history.clear();
            }
            writer->write_frame(state, contacts, counts, history);
            if (measuring.has_profiles()) {
                writer->append_profiles(state.time, measuring.profiles());
            }
            writer->append_series(state.time, row);
        }
        summary.last_row = {state.time};
        summary.last_row.insert(summary.last_row.end(), row.begin(), row.end());
        summary.simulated_time = state.time;
        ++summary.frames;
    };

    // The instants are computed one by one: the list of them may be long (up to
    // max_output_frames, core/scene_limits.hpp).
    const auto instants =
        static_cast<std::size_t>(output_instant_count(scene.duration, scene.output_interval));
    try {
        // A continued run's frame is the source's: its first frame is the next instant.
        std::size_t first = 1;
        if (continued) {
            first = first_instant_after(state.time, scene.duration, scene.output_interval);
        } else {
            method.start(state);
            record(true);
        }
        // After the frame of a stage's start: the next stage's method goes on from the state and
        // the history of the one before (core/method.hpp restore; free flight keeps none).
        MethodHistory handed;
        const auto next_stage = [&](std::size_t k) {
            if (phase + 1 >= phases.size() || phases[phase + 1].first_instant != k) {
                return;
            }
            phases[phase].method->history(state, handed);
            ++phase;
            phases[phase].method->restore(state, handed);
        };

        const double last = output_instant(instants - 1, scene.duration, scene.output_interval);
        for (std::size_t k = first; k < instants; ++k) {
            if (stop_value() != 0) {
                summary.interrupted_by = stop_value();
                break;
            }
            const double before = state.time;
            phases[phase].method->advance(state,
                                          output_instant(k, scene.duration, scene.output_interval));
            check_finite<D>(state, method.name(), summary.simulated_time);
            // A method stopped before its first step of the interval has nothing new to record.
            if (state.time != before || stop_value() == 0) {
                record(true);
                if (stop_value() == 0) {
                    next_stage(k);
                }
            }
            if (options.progress) {
                options.progress(state.time);
            }
        }
        if (summary.interrupted_by == 0 && stop_value() != 0 && summary.simulated_time < last) {
            summary.interrupted_by = stop_value();
        }
        if (writer) {
            writer->finish(summary.interrupted_by != 0 ? "interrupted" : "completed");
        }
    } catch (const RunFailure& failure) {
        summary.failed = true;
        summary.failure = failure.what();
        if (failure.state_valid()) {
            record(false);
        }
        if (writer) {
            writer->finish(std::string("failed: ") + failure.what());
        }
    }
    for (const Phase<D>& p : phases) {
        summary.steps += p.method->steps();
        for (const std::string& w : p.method->warnings()) {
            summary.warnings.push_back(w);
        }
    }
    summary.wall_seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - clock_start).count();
    return result;
}

template RunResult<2> run<2>(const Scene<2>&, Method<2>&, const RunOptions&);
template RunResult<3> run<3>(const Scene<3>&, Method<3>&, const RunOptions&);

} // namespace grains
