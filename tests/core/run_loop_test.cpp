// The driver: output instants, what a run writes, and what a failing run keeps.
#include "core/errors.hpp"
#include "core/run_loop.hpp"
#include "core/run_reader.hpp"
#include "core/scene_reader.hpp"
#include "solvers/free/free_flight.hpp"

#include <catch2/catch.hpp>

#include <atomic>
#include <filesystem>
#include <unistd.h>

using namespace grains;

namespace {

std::filesystem::path scratch(const std::string& name) {
    const std::filesystem::path dir = std::filesystem::temp_directory_path() /
                                      ("grains_run_loop_test_" + std::to_string(getpid()));
    std::filesystem::create_directories(dir);
    return dir / name;
}

// A method that advances like free flight and fails at a chosen time: the driver's failure path,
// before any physics method can diverge on purpose.
class FailingAt final : public Method<2> {
  public:
    FailingAt(const Scene<2>& scene, double when, bool restore)
        : free_(scene), when_(when), restore_(restore) {}
    std::string name() const override { return "failing"; }
    std::vector<std::string> series_names() const override { return {"marker"}; }
    void series_values(std::span<double> out) const override { out[0] = 42.0; }
    void advance(State<2>& state, double until) override {
        if (until > when_) {
            const State<2> good = state;
            free_.advance(state, until);
            state.position[0].x() = std::numeric_limits<double>::quiet_NaN();
            if (restore_) {
                state = good;
            }
            throw RunFailure("grain 0 diverged at t = " + std::to_string(until), restore_);
        }
        free_.advance(state, until);
    }

  private:
    FreeFlight<2> free_;
    double when_;
    bool restore_;
};

// A method that steps free flight by 0.01 and checks the stop flag at every step, as md and cd
// do; at `when` it sets the flag itself, as a signal handler would.
class SteppingStopped final : public Method<2> {
  public:
    SteppingStopped(const Scene<2>& scene, std::atomic<int>& flag, double when)
        : free_(scene), flag_(flag), when_(when) {}
    std::string name() const override { return "stepping"; }
    void advance(State<2>& state, double until) override {
        while (state.time + 0.01 <= until + 1e-12 && !this->stop_requested()) {
            free_.advance(state, state.time + 0.01);
            if (state.time >= when_) {
                flag_.store(15);
            }
        }
    }

  private:
    FreeFlight<2> free_;
    std::atomic<int>& flag_;
    double when_;
};

Scene<2> two_grains() {
    const AnyScene any = read_scene_text(R"(dimension = 2
duration = 1.0
output_interval = 0.1
gravity = [0, -1]
[[grain]]
position = [0, 0]
velocity = [1, 0]
diameter = 1
density = 1
[[grain]]
position = [5, 0]
diameter = 1
density = 1
)",
                                         "two.toml");
    return std::get<Scene<2>>(any);
}

} // namespace

TEST_CASE("output instants are k·Δ, then the duration", "[core][run_loop]") {
    CHECK(output_times(1.0, 0.25) == std::vector<double>{0.0, 0.25, 0.5, 0.75, 1.0});
    const std::vector<double> t = output_times(1.0, 0.3);
    CHECK(t == std::vector<double>{0.0, 0.3, 0.6, 0.3 * 3, 1.0});
    // 0.1 does not divide 1 exactly in binary, yet 1.0 is the last instant and only once.
    const std::vector<double> tenth = output_times(1.0, 0.1);
    CHECK(tenth.size() == 11);
    CHECK(tenth.back() == 1.0);
    CHECK(tenth[3] == 3 * 0.1);
    CHECK(output_times(2.0, 2.0) == std::vector<double>{0.0, 2.0});
}

TEST_CASE("a run writes one frame and one series row per output instant", "[core][run_loop]") {
    const Scene<2> scene = two_grains();
    FreeFlight<2> method(scene);
    RunOptions options;
    options.output = scratch("free.h5");
    const RunResult<2> result = run<2>(scene, method, options);
    CHECK_FALSE(result.summary.failed);
    CHECK(result.summary.frames == 11);
    CHECK(result.summary.simulated_time == 1.0);
    RunReader reader(options.output);
    CHECK(reader.status() == "completed");
    CHECK(reader.method() == "free");
    REQUIRE(reader.frame_count() == 11);
    CHECK(reader.series_length() == 11);
    const std::vector<double> time = reader.read_series("time");
    CHECK(time == output_times(1.0, 0.1));
    const std::vector<double> ke = reader.read_series("kinetic_energy");
    const std::vector<double> pe = reader.read_series("gravitational_energy");
    // Free flight conserves E_k + E_g exactly up to round-off.
    for (std::size_t k = 0; k < ke.size(); ++k) {
        CHECK(ke[k] + pe[k] == Approx(ke[0] + pe[0]).epsilon(1e-13));
    }
    const State<2> last = reader.read_state<2>(10);
    CHECK(last.position == result.state.position);
    CHECK(last.velocity == result.state.velocity);
}

TEST_CASE("a failing run keeps its frames, adds the restored state and says why",
          "[core][run_loop]") {
    const Scene<2> scene = two_grains();
    for (bool restore : {false, true}) {
        FailingAt method(scene, 0.45, restore);
        RunOptions options;
        options.output = scratch(restore ? "restored.h5" : "failed.h5");
        const RunResult<2> result = run<2>(scene, method, options);
        CHECK(result.summary.failed);
        CHECK(result.summary.failure == "grain 0 diverged at t = 0.500000");
        RunReader reader(options.output);
        CHECK(reader.status() == "failed: grain 0 diverged at t = 0.500000");
        // Frames at 0 … 0.4, then the state restored at 0.4 once more when it was valid.
        CHECK(reader.frame_count() == (restore ? 6u : 5u));
        CHECK(reader.read_series("marker").back() == 42.0);
        const State<2> last = reader.read_state<2>(reader.frame_count() - 1);
        CHECK(last.position[0].allFinite());
    }
}

namespace {

// A method that advances like free flight but leaves a NaN in its state at a chosen time,
// without reporting it: what cd, ed or free would do on a scene whose numbers overflow.
class SilentNaNAt final : public Method<2> {
  public:
    SilentNaNAt(const Scene<2>& scene, double when) : free_(scene), when_(when) {}
    std::string name() const override { return "silent"; }
    void advance(State<2>& state, double until) override {
        free_.advance(state, until);
        if (until > when_) {
            state.velocity[1].y() = std::numeric_limits<double>::infinity();
        }
    }

  private:
    FreeFlight<2> free_;
    double when_;
};

} // namespace

TEST_CASE("a non-finite state at an output instant is a run failure, not a completed run",
          "[core][run_loop]") {
    const Scene<2> scene = two_grains();
    SilentNaNAt method(scene, 0.45);
    RunOptions options;
    options.output = scratch("silent.h5");
    const RunResult<2> result = run<2>(scene, method, options);
    CHECK(result.summary.failed);
    CHECK(result.summary.failure ==
          "silent diverged: grain 1 has a non-finite position, velocity or spin at t = 0.5 (the "
          "last good frame is t = 0.4)");
    RunReader reader(options.output);
    CHECK(reader.status().rfind("failed: silent diverged", 0) == 0);
    REQUIRE(reader.frame_count() == 5u); // 0 … 0.4: the non-finite state is not written
    CHECK(reader.read_state<2>(4).velocity[1].allFinite());
}

TEST_CASE("a finite state whose energy overflows is a run failure, not a completed run",
          "[core][run_loop]") {
    // Free fall under g = 1e308 from t = 0: positions and velocities stay finite to t = 1 (|v| ≤
    // 1e308), the kinetic energy ½ m v² overflows as soon as |v| passes about 1.6e154. Before the
    // series were checked, ed ran this to "completed" with an infinite kinetic energy.
    const Scene<2> scene =
        std::get<Scene<2>>(read_scene_text("dimension = 2\nduration = 1.0\noutput_interval = 0.1\n"
                                           "gravity = [0, -1e308]\n[[grain]]\nposition = [0, 0]\n"
                                           "diameter = 1\ndensity = 1\n",
                                           "overflow.toml"));
    FreeFlight<2> method(scene);
    RunOptions options;
    options.output = scratch("overflow.h5");
    const RunResult<2> result = run<2>(scene, method, options);
    CHECK(result.summary.failed);
    CHECK(result.summary.failure ==
          "free diverged: kinetic_energy = inf at t = 0.1 (the last good frame is t = 0)");
    RunReader reader(options.output);
    CHECK(reader.status().rfind("failed: free diverged: kinetic_energy", 0) == 0);
    CHECK(reader.frame_count() == 1u);
}

TEST_CASE("the output instants are computed one by one, as output_times lists them",
          "[core][run_loop]") {
    for (const auto& [duration, interval] :
         std::vector<std::pair<double, double>>{{1.0, 0.3}, {1.0, 0.1}, {2.0, 2.0}, {0.05, 1e-3}}) {
        const std::vector<double> times = output_times(duration, interval);
        REQUIRE(output_instant_count(duration, interval) == static_cast<double>(times.size()));
        for (std::size_t k = 0; k < times.size(); ++k) {
            CHECK(output_instant(k, duration, interval) == times[k]);
        }
    }
    // An interval far below the duration counts its instants without listing them.
    CHECK(output_instant_count(0.05, 5e-324) == std::numeric_limits<double>::infinity());
    CHECK(output_instant_count(1.0, 1e-12) == Approx(1e12 + 1));
}

TEST_CASE("a stop flag ends the run within a step: the state reached, status interrupted",
          "[core][run_loop]") {
    const Scene<2> scene = two_grains();
    std::atomic<int> flag{0};
    SteppingStopped method(scene, flag, 0.335);
    RunOptions options;
    options.output = scratch("interrupted.h5");
    options.stop = &flag;
    const RunResult<2> result = run<2>(scene, method, options);
    CHECK(!result.summary.failed);
    CHECK(result.summary.interrupted_by == 15);
    CHECK(result.summary.simulated_time == Approx(0.34));
    const RunReader reader(options.output);
    CHECK(reader.status() == "interrupted");
    // Frames at 0, 0.1, 0.2, 0.3, then the state at 0.34 where the method stopped.
    REQUIRE(reader.frame_count() == 5);
    CHECK(reader.frame_time(4) == Approx(0.34));
    CHECK(reader.series_length() == 5);

    // A flag set before a run starts: the first frame, then nothing more.
    SteppingStopped again(scene, flag, 0.0);
    options.output = scratch("stopped_at_once.h5");
    const RunResult<2> at_once = run<2>(scene, again, options);
    CHECK(at_once.summary.interrupted_by == 15);
    CHECK(RunReader(options.output).frame_count() == 1);
}
