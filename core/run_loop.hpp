#pragma once
// The driver every method runs under: output instants, series rows, frames, and failure.
//
//   t_k = k · output_interval for k = 0, 1, … while t_k ≤ duration, then duration itself if the
//   interval does not divide it. At each instant: the method's state is recorded as a frame
//   (positions, velocities, spins, contacts) and a row of the series — the common observables
//   (core/observables.hpp) followed by the method's own.
//
// A RunFailure thrown by the method ends the run: the file keeps every frame written so far,
// gains the method's last good state as a final frame if the method restored it, and its status
// attribute says why the run failed.
// A state with a non-finite position, velocity, spin or orientation at an output instant is a
// RunFailure of the driver's own, whatever the method: it is not written, so the file ends on
// the last finite frame.
//
// Stages (a scene's [[stage]] tables, core/scene_stages.hpp): after the frame of a stage's start
// t_k is recorded, the driver takes the method's history (Method::history), builds the method
// anew from the stage's scene (RunOptions::make_method) and restores it from that history in
// place of start(), as a run continued from that frame with the stage's scene would
// (core/continuation.hpp): the state carries over, the frame at t_k is the last of the stage
// before. A method that keeps no history (free) is started on the state instead. The series are
// the same in every stage (a stage that changes them is a SceneError before the file is
// created), as is the method. A continued run whose frame lies in stage s goes on in stage s.
//
// A stop flag set from outside (a signal handler sets it to the signal's number) ends the run
// early: the frame being written is finished, the method returns from advance() within a step
// (md, cd) or 1024 events (ed), the state it reached is written as a last frame (its time is
// then not an output instant), and the status attribute is "interrupted". A flag set after the
// last output instant was recorded leaves a completed run.
#include "core/method.hpp"
#include "core/scene.hpp"

#include <atomic>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <string>
#include <vector>

namespace grains {

template <int D>
using MethodMaker = std::function<std::unique_ptr<Method<D>>(const Scene<D>&)>;

struct RunOptions {
    std::filesystem::path output;              // HDF5 file; empty: nothing written
    std::function<void(double time)> progress; // called by the method while advancing
    const std::atomic<int>* stop = nullptr;    // nonzero: stop (see above); nullptr: never
    // The run's method built from a stage's scene (solvers/registry.hpp make_method): needed by
    // scenes with stages only.
    MethodMaker<2> make_method_2d = {};
    MethodMaker<3> make_method_3d = {};
};

struct RunSummary {
    std::string method;
    std::size_t grains = 0;
    double simulated_time = 0.0; // time of the last frame
    double wall_seconds = 0.0;
    std::uint64_t steps = 0;
    std::size_t frames = 0;
    std::vector<std::string> series_names; // including "time"
    std::vector<double> last_row;          // the last series row, same order
    bool failed = false;
    std::string failure;               // the RunFailure message
    int interrupted_by = 0;            // the stop flag's value when the run stopped early
    std::vector<std::string> warnings; // the method's, at the end of the run

    // The value of a series in the last row; NaN if there is no such series.
    double last(const std::string& series) const;
};

template <int D>
struct RunResult {
    RunSummary summary;
    State<D> state; // at the end of the run (or the last good state after a failure)
};

// The output instants of a scene (see above), as a list; the driver itself computes them one
// by one (core/scene.hpp output_instant).
std::vector<double> output_times(double duration, double interval);

template <int D>
RunResult<D> run(const Scene<D>& scene, Method<D>& method, const RunOptions& options);

extern template RunResult<2> run<2>(const Scene<2>&, Method<2>&, const RunOptions&);
extern template RunResult<3> run<3>(const Scene<3>&, Method<3>&, const RunOptions&);

} // namespace grains
