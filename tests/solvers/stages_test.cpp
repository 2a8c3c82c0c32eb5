// Stages of a scene ([[stage]] tables, core/scene_stages.hpp, core/run_loop.hpp): a staged run is,
// bit for bit, its first stage followed by a run continued (`from`) with the next stage's
// overrides, for md (its tangential springs) and cd (its warm start); a continued staged run is
// the uninterrupted one; what a stage changes acts from its start on (a tilted gravity, a lower
// friction, a wall's and a body's velocity, a cell's shear rate); and every bad stage is a
// SceneError naming the stage.
#include "core/errors.hpp"
#include "core/run_loop.hpp"
#include "core/run_reader.hpp"
#include "core/scene_reader.hpp"
#include "solvers/registry.hpp"
#include "tests/support/raised_wall.hpp"
#include "tests/support/same_bits.hpp"
#include "tests/support/walled_pack.hpp"

#include <catch2/catch.hpp>

#include <omp.h>

#include <cmath>
#include <filesystem>
#include <sstream>
#include <unistd.h>

using namespace grains;

namespace {

std::filesystem::path stages_dir() {
    const std::filesystem::path dir =
        std::filesystem::temp_directory_path() / ("grains_stages_" + std::to_string(getpid()));
    std::filesystem::create_directories(dir);
    return dir;
}

// 5 × 4 grains of diameters 0.95 … 0.99 on a square lattice of spacing 1 between a floor and a
// servo-controlled lid (tests/support/walled_pack.hpp): falling into lasting, sliding contacts.
std::string staged_pack(const std::string& stages) {
    std::ostringstream s;
    s.precision(17);
    s << test::walled_pack(5, 7, 4.4);
    for (int a = 0; a < 4; ++a) {
        for (int b = 0; b < 5; ++b) {
            const int k = 5 * a + b;
            s << "[[grain]]\nposition = [" << 0.5 + b << ", " << 0.5 + a << "]\nvelocity = ["
              << 0.1 * std::sin(1.7 * k) << ", " << 0.1 * std::cos(2.3 * k)
              << "]\ndiameter = " << 0.95 + 0.01 * (k % 5) << "\ndensity = 1\n";
        }
    }
    return s.str() + stages;
}

// Stage 1 from t = 0.1 (frame 5): a lower friction, gravity tilted along x, a lighter lid.
const std::string pack_stage = R"([[stage]]
start = 0.1
set = ["law.friction=0.1", "gravity=[2.0, -9.81]", "wall.1.pressure=1"]
)";

template <int D = 2>
Scene<D> staged_scene(const std::string& text, const std::string& name,
                      std::span<const std::string> overrides = {}) {
    return std::get<Scene<D>>(read_scene_text(text, (stages_dir() / name).string(), overrides));
}

template <int D = 2>
RunSummary staged_run(const Scene<D>& scene, const std::string& method,
                      const std::filesystem::path& output) {
    std::unique_ptr<Method<D>> m = make_method<D>(method, scene);
    RunOptions options;
    options.output = output;
    set_stage_methods(options, method);
    const RunResult<D> result = run<D>(scene, *m, options);
    REQUIRE_FALSE(result.summary.failed);
    return result.summary;
}

// Frames `first` … of `a` against frames 0 … of `b`, and the same rows of every series.
void same_run_from(const RunReader& a, std::size_t first, const RunReader& b,
                   const std::string& what) {
    REQUIRE(b.frame_count() == a.frame_count() - first);
    for (std::size_t f = 0; f < b.frame_count(); ++f) {
        INFO(what << ": frame " << f + first);
        CHECK(test::same_state(a.read_state<2>(f + first), b.read_state<2>(f)));
        CHECK(test::same_bits(a.read_contacts<2>(f + first).force, b.read_contacts<2>(f).force));
    }
    for (const std::string& series : a.series_names()) {
        INFO(what << ": series " << series);
        std::vector<double> x = a.read_series(series);
        x.erase(x.begin(), x.begin() + static_cast<std::ptrdiff_t>(first));
        CHECK(test::same_bits(x, b.read_series(series)));
    }
}

// The staged run against stage 0 run alone, then continued from the frame of stage 1's start
// with stage 1's overrides.
void check_staged_is_continued(const std::string& method) {
    const std::filesystem::path dir = stages_dir();
    const std::filesystem::path staged = dir / (method + "_staged.h5");
    const std::filesystem::path plain = dir / (method + "_plain.h5");
    const std::filesystem::path continued = dir / (method + "_continued.h5");
    staged_run(staged_scene(staged_pack(pack_stage), method + "_staged.toml"), method, staged);
    staged_run(staged_scene(staged_pack(""), method + "_plain.toml"), method, plain);
    const std::vector<std::string> stage_1 = {"from=" + plain.filename().string(), "from_frame=5",
                                              "law.friction=0.1", "gravity=[2.0, -9.81]",
                                              "wall.1.pressure=1"};
    staged_run(staged_scene(staged_pack(""), method + "_continued.toml", stage_1), method,
               continued);
    const RunReader a(staged), b(plain), c(continued);
    REQUIRE(a.frame_count() == 11);
    // Stage 0 is the plain run up to the stage's start, frame 5 included.
    for (std::size_t f = 0; f <= 5; ++f) {
        INFO(method << ": frame " << f);
        CHECK(test::same_state(a.read_state<2>(f), b.read_state<2>(f)));
    }
    same_run_from(a, 6, c, method + " staged and continued");
    // The stage changed the run: the plain run differs after its start.
    CHECK_FALSE(test::same_state(a.read_state<2>(10), b.read_state<2>(10)));
    std::size_t touching = 0;
    for (std::size_t f = 6; f < a.frame_count(); ++f) {
        touching += a.read_contacts<2>(f).size();
    }
    CHECK(touching > 10 * 5);
}

} // namespace

TEST_CASE("md: a staged run is its first stage then a run continued with the next stage's "
          "overrides, bit for bit",
          "[solvers][stages]") {
    check_staged_is_continued("md");
    // With 2 threads, the same bits.
    const int saved = omp_get_max_threads();
    omp_set_num_threads(2);
    const std::filesystem::path two = stages_dir() / "md_staged_2.h5";
    staged_run(staged_scene(staged_pack(pack_stage), "md_staged_2.toml"), "md", two);
    omp_set_num_threads(saved);
    same_run_from(RunReader(stages_dir() / "md_staged.h5"), 0, RunReader(two), "2 threads");
}

TEST_CASE("cd: a staged run carries the warm start: the solver's iterations after the stage's "
          "start are those of the continued run",
          "[solvers][stages]") {
    check_staged_is_continued("cd");
    const RunReader a(stages_dir() / "cd_staged.h5"), c(stages_dir() / "cd_continued.h5");
    std::vector<double> x = a.read_series("solver_iterations");
    x.erase(x.begin(), x.begin() + 6);
    CHECK(test::same_bits(x, c.read_series("solver_iterations")));
    double iterations = 0.0;
    for (const double n : x) {
        iterations += n;
    }
    CHECK(iterations > 0.0);
}

TEST_CASE("a staged run continued from a frame of either stage is the uninterrupted run",
          "[solvers][stages]") {
    const std::filesystem::path dir = stages_dir();
    const std::filesystem::path full = dir / "resumed_full.h5";
    const std::string text = staged_pack(pack_stage);
    staged_run(staged_scene(text, "resumed.toml"), "md", full);
    // Frame 3 lies in stage 0 (the continued run enters stage 1 at frame 5), frame 5 is stage
    // 1's start, frame 7 lies in stage 1.
    for (const std::size_t K : {3, 5, 7}) {
        const std::filesystem::path part = dir / ("resumed_" + std::to_string(K) + ".h5");
        const std::vector<std::string> from = {"from=resumed_full.h5",
                                               "from_frame=" + std::to_string(K)};
        staged_run(staged_scene(text, "resumed.toml", from), "md", part);
        same_run_from(RunReader(full), K + 1, RunReader(part), "from frame " + std::to_string(K));
    }
}

namespace {

// A disk resting on a floor (kn = 1e6: the overlap m g / kn = 8e-6 d) with friction 0.5;
// stage 1 tilts gravity by θ (sin θ = 0.6): tan θ = 0.75 < 3 μ, so the disk rolls without
// slipping, a = g sin θ / (1 + I/(m r²)) = (2/3) g sin θ = 4; stage 2 lowers the friction to 0.1
// < tan θ / 3, so it slides, a = g (sin θ − μ cos θ) = 5.2.
std::string incline_scene() {
    const double overlap = (std::acos(-1.0) / 4) * 10.0 / 1e6;
    std::ostringstream s;
    s.precision(17);
    s << R"(dimension = 2
duration = 0.6
output_interval = 0.05
gravity = [0, -10]
[law]
kn = 1e6
friction = 0.5
restitution = 0.5
[md]
allow_initial_overlap = true
[[wall]]
point = [0, 0]
normal = [0, 1]
[[grain]]
position = [0, )"
      << 0.5 - overlap << R"(]
diameter = 1
density = 1
[[stage]]
start = 0.1
set = ["gravity=[6.0, -8.0]"]
[[stage]]
start = 0.35
set = ["law.friction=0.1"]
)";
    return s.str();
}

} // namespace

TEST_CASE("md: a tilted gravity and a lower friction act from their stage's start: rolling, "
          "then sliding, at the analytic accelerations",
          "[solvers][stages]") {
    const std::filesystem::path output = stages_dir() / "incline.h5";
    staged_run(staged_scene(incline_scene(), "incline.toml"), "md", output);
    const RunReader r(output);
    REQUIRE(r.frame_count() == 13);
    const auto vx = [&](std::size_t f) { return r.read_state<2>(f).velocity[0].x(); };
    const auto t = [&](std::size_t f) { return r.read_state<2>(f).time; };
    // Stage 0: at rest (the overlap balances gravity).
    CHECK(std::abs(vx(2)) < 1e-12);
    // The mean acceleration between two frames of a stage, one interval after its start (the
    // tangential spring loads within a few of its periods, 2π √(m/kt) ≈ 6e-3).
    const double rolling = (vx(6) - vx(3)) / (t(6) - t(3));
    const double sliding = (vx(12) - vx(8)) / (t(12) - t(8));
    INFO("rolling " << rolling << ", sliding " << sliding);
    // The tangential spring and the damping oscillate about the mean force, and the disk rides
    // m g / kn deep: 1e-4 (measured: 4e-6 rolling, below 1e-9 sliding).
    CHECK(rolling == Approx(4.0).epsilon(1e-4));
    CHECK(sliding == Approx(5.2).epsilon(1e-4));
}

namespace {

// A grain far above a floor rising at 0.5, which reverses at t = 0.4.
std::string moving_wall_scene() {
    return test::raised_wall_scene() + R"([[stage]]
start = 0.4
set = ["wall.0.velocity=[0.0, -0.25]"]
)";
}

} // namespace

TEST_CASE("a wall's and a body's velocity and a cell's shear rate changed at a stage show in "
          "the boundary series from the stage's start",
          "[solvers][stages]") {
    const std::string wall = moving_wall_scene();
    const std::filesystem::path dir = stages_dir();
    for (const std::string method : {"md", "cd", "free"}) {
        INFO(method);
        const std::filesystem::path output = dir / ("wall_" + method + ".h5");
        staged_run(staged_scene(wall, "wall.toml"), method, output);
        const std::vector<double> h = RunReader(output).read_series("wall_0_displacement");
        REQUIRE(h.size() == 11);
        for (std::size_t f = 0; f <= 4; ++f) {
            CHECK(h[f] == Approx(0.5 * 0.1 * static_cast<double>(f)).margin(1e-12));
        }
        for (std::size_t f = 5; f <= 10; ++f) {
            CHECK(h[f] == Approx(0.2 - 0.25 * 0.1 * static_cast<double>(f - 4)).margin(1e-12));
        }
    }
    // A rigid body of one glued grain dragged at 0.5 along x, reversed at t = 0.4.
    const std::string body = R"(dimension = 2
duration = 1
output_interval = 0.1
[law]
kn = 1e4
[cd]
timestep = 0.01
[[body]]
velocity = [0.5, 0]
[[grain]]
position = [0, 0]
diameter = 1
density = 1
body = 0
[[stage]]
start = 0.4
set = ["body.0.velocity=[-0.25, 0.0]"]
)";
    for (const std::string method : {"md", "cd", "free"}) {
        INFO(method << ", body");
        const std::filesystem::path output = dir / ("body_" + method + ".h5");
        staged_run(staged_scene(body, "body.toml"), method, output);
        const RunReader r(output);
        const std::vector<double> x = r.read_series("body_0_displacement_x");
        REQUIRE(x.size() == 11);
        for (std::size_t f = 0; f <= 10; ++f) {
            const double expected =
                f <= 4 ? 0.05 * static_cast<double>(f) : 0.2 - 0.025 * static_cast<double>(f - 4);
            CHECK(x[f] == Approx(expected).margin(1e-12));
            // The body's grain goes with it, through the stage's start (no restart of the drive).
            CHECK(r.read_state<2>(f).position[0].x() == Approx(expected).margin(1e-12));
        }
    }
    const std::string cell = R"(dimension = 2
duration = 1
output_interval = 0.1
[law]
kn = 1e4
[cell]
lower = [0, 0]
upper = [4, 4]
shear_rate = 0.5
[[grain]]
position = [1, 1]
diameter = 1
density = 1
[[stage]]
start = 0.3
set = ["cell.shear_rate=-1.0"]
)";
    const std::filesystem::path output = dir / "cell.h5";
    staged_run(staged_scene(cell, "cell.toml"), "md", output);
    // The offset of the top image, γ̇ L t: 0.5 · 4 up to t = 0.3, then −1 · 4.
    const std::vector<double> x = RunReader(output).read_series("cell_shear_displacement");
    REQUIRE(x.size() == 11);
    for (std::size_t f = 0; f <= 3; ++f) {
        CHECK(x[f] == Approx(2.0 * 0.1 * static_cast<double>(f)).margin(1e-9));
    }
    for (std::size_t f = 4; f <= 10; ++f) {
        CHECK(x[f] == Approx(0.6 - 4.0 * 0.1 * static_cast<double>(f - 3)).margin(1e-9));
    }
}

namespace {

// The SceneError message of reading `stages` after the pack and running it with `method`, or
// "" when it runs.
std::string stage_error(const std::string& stages, const std::string& method = "md",
                        const std::string& base = staged_pack("")) {
    try {
        const Scene<2> scene = staged_scene(base + stages, "bad_stage.toml");
        std::unique_ptr<Method<2>> m = make_method<2>(method, scene);
        RunOptions options;
        set_stage_methods(options, method);
        run<2>(scene, *m, options);
    } catch (const SceneError& e) {
        return e.what();
    }
    return "";
}

} // namespace

TEST_CASE("a bad stage is a SceneError naming the stage and what is wrong", "[solvers][stages]") {
    using Catch::Matchers::Contains;
    const auto stage = [](const std::string& start, const std::string& set) {
        return "[[stage]]\nstart = " + start + "\nset = [" + set + "]\n";
    };
    CHECK_THAT(stage_error(stage("0.05", "\"law.friction=0.1\"")),
               Contains("[[stage]] 1 start = 0.05: must be an output instant k · output_interval "
                        "(output_interval = 0.02): the nearest are 0.04 and 0.06"));
    CHECK_THAT(stage_error(stage("0.2", "\"law.friction=0.1\"")),
               Contains("must be before duration = 0.2"));
    CHECK_THAT(
        stage_error(stage("0.1", "\"law.friction=0.1\"") + stage("0.06", "\"law.friction=0.2\"")),
        Contains("[[stage]] 2 start = 0.06: must be after the start of the stage before"));
    CHECK_THAT(
        stage_error(stage("0.1", "\"law.friction=0.1\"") + stage("0.14", "\"law.friction=-1\"")),
        Contains("[[stage]] 2: set law.friction=-1"));
    CHECK_THAT(stage_error(stage("0.1", "\"law.frction=0.1\"")), Contains("[[stage]] 1: "));
    CHECK_THAT(stage_error(stage("0.1", "\"law.frction=0.1\"")), Contains("frction"));
    CHECK_THAT(stage_error(stage("0.1", "\"grain.3.diameter=0.9\"")),
               Contains("[[stage]] 1: grain 3 changes its diameter"));
    CHECK_THAT(stage_error(stage("0.1", "\"wall.1.point=[0.0, 5.0]\"")),
               Contains("[[stage]] 1: wall 1 changes its point or normal"));
    CHECK_THAT(stage_error(stage("0.1", "\"duration=1.0\"")),
               Contains("a stage cannot change dimension, duration"));
    CHECK_THAT(stage_error(stage("0.1", "\"output_interval=0.01\"")),
               Contains("\"output_interval=0.01\": a stage cannot change"));
    // The moving wall's scene has no box: a second stage's periodic box is refused.
    CHECK_THAT(stage_error(stage("0.5", "\"box.lower=[-5.0, -5.0]\", \"box.upper=[5.0, 10.0]\", "
                                        "\"box.periodic=[true, false]\""),
                           "md", moving_wall_scene()),
               Contains("[[stage]] 2: axis 0 is not periodic in the scene, periodic in the stage"));
    // The method is the run's: a key `method` is no key of a scene.
    CHECK_THAT(stage_error(stage("0.1", "\"method=cd\"")), Contains("[[stage]] 1: "));
    // A stage its method refuses (md's time step too long for the stage's stiffness) names it.
    CHECK_THAT(stage_error(stage("0.1", "\"md.timestep=1.0\"")), Contains("[[stage]] 1: "));
    CHECK_THAT(stage_error("", "ed", moving_wall_scene()),
               Contains("ed does not run scenes with [[stage]] tables"));
    CHECK(stage_error(stage("0.1", "\"law.friction=0.1\"")).empty());
}

TEST_CASE("a staged run's file lists its stages", "[solvers][stages]") {
    const std::filesystem::path output = stages_dir() / "listed.h5";
    const Scene<2> scene = staged_scene(staged_pack(pack_stage), "listed.toml");
    REQUIRE(scene.stages.size() == 1);
    CHECK(scene.stages[0].instant == 5);
    CHECK(scene.stages[0].scene->law.friction == 0.1);
    staged_run(scene, "free", output);
    const RunReader r(output);
    CHECK(r.scene_text().find("[[stage]]") != std::string::npos);
    CHECK(r.stage_start() == std::vector<double>{0.1});
    CHECK(r.stage_set() ==
          std::vector<std::string>{"law.friction=0.1\ngravity=[2.0, -9.81]\nwall.1.pressure=1"});
}
