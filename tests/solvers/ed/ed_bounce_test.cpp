// Validation case 5 (validation/ed/README.md): a ball dropped on a floor under gravity. Its
// apex heights are e_N^{2k} h_0 exactly; its bounces accumulate at the finite time
//     t_∞ = t_1 + 2 e v_1 / (g (1 − e)),  t_1 = √(2 h_0/g), v_1 = √(2 g h_0),
// where ed must stop with a diagnostic naming the ball and the floor (tc = 0), or, with the TC
// model, bounce on elastically with a period below t_c (never a hang).
#include "core/errors.hpp"
#include "core/run_loop.hpp"
#include "core/scene_reader.hpp"
#include "solvers/ed/event_driven.hpp"

#include <catch2/catch.hpp>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

using namespace grains;

namespace {

const std::filesystem::path bounce_scene =
    std::filesystem::path(GRAINS_SOURCE_DIR) / "validation/ed/bounce.toml";

template <int D>
Scene<D> bounce(std::vector<std::string> overrides = {}) {
    AnyScene any = read_scene_file(bounce_scene, overrides);
    REQUIRE(dimension_of(any) == D);
    return std::get<Scene<D>>(std::move(any));
}

} // namespace

TEST_CASE("a ball bouncing on a floor: apex heights e^{2k} h_0", "[solvers][ed][bounce]") {
    const Scene<2> scene = bounce<2>();
    const double e = scene.law.restitution, g = -scene.gravity.y();
    const double r = 0.5 * scene.grains.diameter[0];
    const double floor = scene.walls[0].point.y();
    const double h0 = scene.initial.position[0].y() - r - floor;
    const double t1 = std::sqrt(2 * h0 / g), v1 = std::sqrt(2 * g * h0);
    EventDriven<2> ed(scene);
    State<2> state = scene.initial;
    ed.start(state);
    double impact = t1;
    for (int k = 1; k <= 20; ++k) {
        const double vk = std::pow(e, k) * v1;
        const double apex = impact + vk / g;
        ed.advance(state, apex);
        const double height = state.position[0].y() - r - floor;
        // Each flight is computed exactly from the previous impact: round-off grows with k
        // through the impact times only, 10⁻¹³ relative at most for 20 bounces.
        CHECK(height == Approx(std::pow(e, 2 * k) * h0).epsilon(1e-11));
        CHECK(state.velocity[0].y() == Approx(0.0).margin(1e-12 * v1));
        CHECK(ed.engine().counts().wall_collisions == static_cast<std::uint64_t>(k));
        impact += 2 * vk / g;
    }
    // No friction: the horizontal motion is untouched.
    CHECK(state.velocity[0].x() == scene.initial.velocity[0].x());
}

TEST_CASE("bounces accumulating at a finite time stop the run with a diagnostic",
          "[solvers][ed][bounce]") {
    const Scene<2> scene = bounce<2>({"duration=12.0", "output_interval=0.5"});
    const double e = scene.law.restitution, g = -scene.gravity.y();
    const double h0 =
        scene.initial.position[0].y() - 0.5 * scene.grains.diameter[0] - scene.walls[0].point.y();
    const double t1 = std::sqrt(2 * h0 / g), v1 = std::sqrt(2 * g * h0);
    const double t_inf = t1 + 2 * e * v1 / (g * (1 - e));
    REQUIRE(t_inf < scene.duration);
    EventDriven<2> ed(scene);
    const auto start = std::chrono::steady_clock::now();
    const RunResult<2> result = run<2>(scene, ed, RunOptions{});
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    INFO(result.summary.failure);
    REQUIRE(result.summary.failed);
    CHECK(result.summary.failure.find("inelastic collapse") != std::string::npos);
    CHECK(result.summary.failure.find("grain 0, wall 0") != std::string::npos);
    // It stops at the accumulation point (the clock stalls there), after a few thousand
    // collisions, in well under a second.
    CHECK(result.summary.simulated_time == Approx(t_inf).epsilon(1e-9));
    CHECK(ed.engine().counts().wall_collisions <= 3 * collapse_block);
    CHECK(seconds < 5.0);
    // The last good frame is the state at the failure: the ball on the floor, at rest.
    CHECK(result.summary.frames ==
          static_cast<std::size_t>(std::floor(t_inf / scene.output_interval)) + 2);
    CHECK(result.state.position[0].y() - 0.5 - scene.walls[0].point.y() ==
          Approx(0.0).margin(1e-12));
    CHECK(std::abs(result.state.velocity[0].y()) < 1e-12);
}

TEST_CASE("with the TC model the ball bounces on, elastically, below t_c",
          "[solvers][ed][bounce]") {
    const double tc = 1e-3;
    const Scene<2> scene =
        bounce<2>({"duration=12.0", "output_interval=0.5", "ed.tc=" + std::to_string(tc)});
    EventDriven<2> ed(scene);
    const RunResult<2> result = run<2>(scene, ed, RunOptions{});
    INFO(result.summary.failure);
    REQUIRE_FALSE(result.summary.failed);
    const double g = -scene.gravity.y();
    // Flights shorter than t_c are elastic: the last dissipative one was at least e t_c long,
    // so the ball keeps a flight time in [e t_c, t_c): a bounce height below g t_c²/8.
    const double e = scene.law.restitution;
    const double vy = std::abs(result.state.velocity[0].y());
    const double v_max = 0.5 * g * tc;
    CHECK(vy <= v_max * (1 + 1e-9));
    const double energy = result.summary.last("kinetic_energy") -
                          0.5 * scene.grains.mass[0] * std::pow(scene.initial.velocity[0].x(), 2);
    CHECK(energy <= 0.5 * scene.grains.mass[0] * v_max * v_max * (1 + 1e-9));
    CHECK(result.summary.last("tc_elastic_collisions") > 1000);
    // The flight time stays above e t_c: the rate of collisions is bounded.
    const double collisions = result.summary.last("wall_collisions");
    CHECK(collisions < scene.duration / (e * tc) + 100);
    // The energy balance closes: E_k + E_g + dissipated is its initial value.
    CHECK(result.summary.last("energy_balance") ==
          Approx(0.5 * scene.grains.mass[0] * std::pow(scene.initial.velocity[0].x(), 2) -
                 scene.grains.mass[0] * scene.gravity.dot(scene.initial.position[0]))
              .epsilon(1e-12));
}
