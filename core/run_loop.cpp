#include "core/run_loop.hpp"

#include "core/boundary_motion.hpp"
#include "core/continuation.hpp"
#include "core/errors.hpp"
#include "core/measurements.hpp"
#include "core/number_text.hpp"
#include "core/observables.hpp"
#include "core/run_writer.hpp"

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
        method.restore(state, c.history);
        summary.simulated_time = state.time;
    }

    // Series: the common observables, the boundary's (core/boundary_motion.hpp), the
    // measurements (core/measurements.hpp), the method's.
    const std::vector<std::string> common = common_series_names<D>();
    const BoundaryMotion<D> boundary(scene);
    const std::vector<std::string> boundary_names = boundary.series_names();
    Measurements<D> measurements(scene);
    const std::vector<std::string> measured = measurements.series_names();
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
        for (const auto& t : measurements.tensor_series()) {
            tensors.push_back({t.name, measured_first + t.first});
        }
        writer->add_tensor_series(tensors);
        if (continued) {
            writer->set_origin(scene.from, continued_frame, state.time);
        }
        if (measurements.has_profiles()) {
            writer->add_profiles(measurements.layer_count(), measurements.axis());
        }
    }
    method.set_progress(options.progress);
    method.set_stop(options.stop);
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
        common_series_values<D>(scene, state, std::span<double>(row.data(), common.size()));
        for (std::size_t k = 0; check && k < common.size(); ++k) {
            if (!std::isfinite(row[k])) {
                throw RunFailure(
                    method.name() + " diverged: " + common[k] + " = " + six_digits(row[k]) +
                    " at t = " + six_digits(state.time) +
                    " (the last good frame is t = " + six_digits(summary.simulated_time) + ")");
            }
        }
        boundary.series_values(
            state, std::span<double>(row.data() + common.size(), boundary_names.size()));
        method.series_values(std::span<double>(row.data() + own_first, own.size()));
        method.contacts(state, contacts);
        measurements.measure(state, contacts,
                             std::span<double>(row.data() + measured_first, measured.size()));
        method.grain_counts(counts);
        if (writer) {
            // The history of a failed run's last state is not one its steps would continue.
            if (check) {
                method.history(state, history);
            } else {
                history.clear();
            }
            writer->write_frame(state, contacts, counts, history);
            if (measurements.has_profiles()) {
                writer->append_profiles(state.time, measurements.profiles());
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
        const double last = output_instant(instants - 1, scene.duration, scene.output_interval);
        for (std::size_t k = first; k < instants; ++k) {
            if (stop_value() != 0) {
                summary.interrupted_by = stop_value();
                break;
            }
            const double before = state.time;
            method.advance(state, output_instant(k, scene.duration, scene.output_interval));
            check_finite<D>(state, method.name(), summary.simulated_time);
            // A method stopped before its first step of the interval has nothing new to record.
            if (state.time != before || stop_value() == 0) {
                record(true);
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
    summary.steps = method.steps();
    summary.warnings = method.warnings();
    summary.wall_seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - clock_start).count();
    return result;
}

template RunResult<2> run<2>(const Scene<2>&, Method<2>&, const RunOptions&);
template RunResult<3> run<3>(const Scene<3>&, Method<3>&, const RunOptions&);

} // namespace grains
