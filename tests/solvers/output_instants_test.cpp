// Every method writes the same output instants (core/run_loop.hpp), so that `grains compare`
// compares the same states: the fixed-step methods (md, cd) step by a divisor of the output
// interval (core/step_grid.hpp) and cover a shorter last interval with shorter equal steps.
#include "core/run_loop.hpp"
#include "core/run_reader.hpp"
#include "core/scene_reader.hpp"
#include "solvers/registry.hpp"

#include <catch2/catch.hpp>

#include <filesystem>
#include <unistd.h>

using namespace grains;

namespace {

// A disk thrown up in free fall beside a floor it never reaches, and a pair that collides:
// output every 0.05 up to 0.52 (the last interval is 0.02). md's automatic step (τ_c/50 of the
// pair) and cd's given step 4e-3 both fail to divide 0.05.
const std::string instants_scene = R"(dimension = 2
duration = 0.52
output_interval = 0.05
gravity = [0, -9.81]
[law]
kn = 1e5
restitution = 0.5
[cd]
timestep = 4e-3
[[wall]]
point = [0, -10]
normal = [0, 1]
[[grain]]
position = [0, 0]
velocity = [0.5, 3]
diameter = 1
density = 1
[[grain]]
position = [5, 0]
velocity = [1, 0]
diameter = 1
density = 1
[[grain]]
position = [6.5, 0]
velocity = [-1, 0]
diameter = 1
density = 1
)";

std::filesystem::path instants_file(const std::string& method) {
    const std::filesystem::path dir = std::filesystem::temp_directory_path() /
                                      ("grains_output_instants_" + std::to_string(getpid()));
    std::filesystem::create_directories(dir);
    return dir / (method + ".h5");
}

} // namespace

TEST_CASE("md, cd, ed and free write their frames at the same instants",
          "[solvers][output_instants]") {
    const Scene<2> scene = std::get<Scene<2>>(read_scene_text(instants_scene, "instants.toml"));
    const std::vector<double> times = output_times(scene.duration, scene.output_interval);
    REQUIRE(times.size() == 12);
    REQUIRE(times.back() == 0.52);
    for (const std::string method : {"md", "cd", "ed", "free"}) {
        INFO(method);
        std::unique_ptr<Method<2>> m = make_method<2>(method, scene);
        RunOptions options;
        options.output = instants_file(method);
        const RunResult<2> result = run<2>(scene, *m, options);
        REQUIRE_FALSE(result.summary.failed);
        const RunReader reader(options.output);
        REQUIRE(reader.frame_count() == times.size());
        for (std::size_t k = 0; k < times.size(); ++k) {
            CHECK(reader.frame_time(k) == times[k]);
        }
        // The thrown disk meets nothing: every method puts it on the parabola at each instant.
        // md's leapfrog and cd's θ = 1/2 scheme are exact for a constant acceleration, also
        // across the change of step before the last instant: round-off only.
        for (std::size_t k = 0; k < times.size(); ++k) {
            const double t = times[k];
            const State<2> s = reader.read_state<2>(k);
            CHECK(s.position[0].x() == Approx(0.5 * t).margin(1e-12));
            CHECK(s.position[0].y() == Approx(3 * t - 0.5 * 9.81 * t * t).margin(1e-12));
            CHECK(s.velocity[0].y() == Approx(3 - 9.81 * t).margin(1e-12));
        }
    }
}

TEST_CASE("a given step that does not divide the output interval is lowered, with a notice",
          "[solvers][output_instants]") {
    const Scene<2> scene = std::get<Scene<2>>(read_scene_text(instants_scene, "instants.toml"));
    std::unique_ptr<Method<2>> cd = make_method<2>("cd", scene);
    const RunResult<2> result = run<2>(scene, *cd, RunOptions{});
    REQUIRE_FALSE(result.summary.failed);
    REQUIRE_FALSE(result.summary.warnings.empty());
    CHECK(result.summary.warnings[0].find("does not divide output_interval = 0.05") !=
          std::string::npos);
    CHECK(result.summary.warnings[0].find("13 steps an interval") != std::string::npos);
    // 10 intervals of 13 steps, then 0.02 in steps of at most 0.05/13: 6 steps.
    CHECK(result.summary.steps == 10 * 13 + 6);
    CHECK(describe_timestep<2>("cd", scene).find("lowered to divide output_interval") !=
          std::string::npos);

    const std::vector<std::string> dividing = {"cd.timestep=5e-3", "md.timestep=1e-4"};
    const Scene<2> divides =
        std::get<Scene<2>>(read_scene_text(instants_scene, "instants.toml", dividing));
    std::unique_ptr<Method<2>> cd5 = make_method<2>("cd", divides);
    CHECK(run<2>(divides, *cd5, RunOptions{}).summary.warnings.empty());
    std::unique_ptr<Method<2>> md = make_method<2>("md", divides);
    const RunResult<2> md_result = run<2>(divides, *md, RunOptions{});
    CHECK(md_result.summary.warnings.empty());
    CHECK(md_result.summary.steps == 5200);
}
