#include "core/run_loop.hpp"

#include "core/errors.hpp"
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
    std::vector<double> times;
    // k·Δ rather than an accumulated sum, so that the instants carry no drift; the relative
    // slack keeps an instant that is duration up to round-off.
    const double count = std::floor(duration / interval * (1.0 + 1e-12));
    for (double k = 0; k <= count; ++k) {
        times.push_back(std::min(k * interval, duration));
    }
    if (duration - times.back() > 1e-12 * duration) {
        times.push_back(duration);
    }
    return times;
}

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

    const std::vector<std::string> common = common_series_names<D>();
    const std::vector<std::string> own = method.series_names();
    std::vector<std::string> names = common;
    names.insert(names.end(), own.begin(), own.end());
    summary.series_names = {"time"};
    summary.series_names.insert(summary.series_names.end(), names.begin(), names.end());

    std::unique_ptr<RunWriter<D>> writer;
    if (!options.output.empty()) {
        writer = std::make_unique<RunWriter<D>>(options.output, scene, method.name(), names);
    }
    method.set_progress(options.progress);
    method.set_stop(options.stop);
    auto stop_value = [&] {
        return options.stop == nullptr ? 0 : options.stop->load(std::memory_order_relaxed);
    };

    std::vector<double> row(names.size());
    FrameContacts<D> contacts;
    FrameGrainCounts counts;
    auto record = [&] {
        common_series_values<D>(scene, state, std::span<double>(row.data(), common.size()));
        method.series_values(std::span<double>(row.data() + common.size(), own.size()));
        method.contacts(state, contacts);
        method.grain_counts(counts);
        if (writer) {
            writer->write_frame(state, contacts, counts);
            writer->append_series(state.time, row);
        }
        summary.last_row = {state.time};
        summary.last_row.insert(summary.last_row.end(), row.begin(), row.end());
        summary.simulated_time = state.time;
        ++summary.frames;
    };

    const std::vector<double> times = output_times(scene.duration, scene.output_interval);
    try {
        method.start(state);
        record();
        for (std::size_t k = 1; k < times.size(); ++k) {
            if (stop_value() != 0) {
                summary.interrupted_by = stop_value();
                break;
            }
            const double before = state.time;
            method.advance(state, times[k]);
            // A method stopped before its first step of the interval has nothing new to record.
            if (state.time != before || stop_value() == 0) {
                record();
            }
        }
        if (summary.interrupted_by == 0 && stop_value() != 0 &&
            summary.simulated_time < times.back()) {
            summary.interrupted_by = stop_value();
        }
        if (writer) {
            writer->finish(summary.interrupted_by != 0 ? "interrupted" : "completed");
        }
    } catch (const RunFailure& failure) {
        summary.failed = true;
        summary.failure = failure.what();
        if (failure.state_valid()) {
            record();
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
