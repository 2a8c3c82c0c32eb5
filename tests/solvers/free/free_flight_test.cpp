// The free-flight method against the exact ballistic trajectory.
#include "core/run_loop.hpp"
#include "core/run_reader.hpp"
#include "core/scene_reader.hpp"
#include "solvers/free/free_flight.hpp"
#include "tests/support/unwrapped.hpp"

#include <catch2/catch.hpp>

#include <filesystem>
#include <random>
#include <unistd.h>

using namespace grains;

using grains::test::unwrapped;

namespace {

template <int D>
Scene<D> random_scene(std::uint64_t seed, bool periodic) {
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    Scene<D> s;
    s.duration = 3.0;
    s.output_interval = 0.1;
    for (int a = 0; a < D; ++a) {
        s.gravity[a] = 5.0 * u(rng);
    }
    if (periodic) {
        s.box.defined = true;
        s.box.lower = Vec<D>::Constant(-2.0);
        s.box.upper = Vec<D>::Constant(3.0);
        s.box.periodic.fill(true);
    }
    for (int k = 0; k < 20; ++k) {
        Vec<D> x, v;
        for (int a = 0; a < D; ++a) {
            x[a] = 1.9 * u(rng);
            v[a] = 10.0 * u(rng);
        }
        Spin<D> w = zero_spin<D>();
        if constexpr (D == 2) {
            w = 4.0 * u(rng);
        } else {
            w = Vec<3>(u(rng), u(rng), u(rng)) * 4.0;
        }
        add_grain<D>(s, x, v, 0.1 + 0.05 * (u(rng) + 1), 1.0, w);
    }
    return s;
}

template <int D>
void check_against_parabola(const Scene<D>& s, const State<D>& st) {
    const double t = st.time;
    for (std::size_t i = 0; i < st.size(); ++i) {
        const Vec<D> x0 = s.initial.position[i], v0 = s.initial.velocity[i];
        const Vec<D> x = x0 + v0 * t + 0.5 * s.gravity * t * t;
        const Vec<D> v = v0 + s.gravity * t;
        // Round-off of a few tens of additions of terms of size |x|: 1e-12 relative.
        const double scale = std::max(1.0, x.cwiseAbs().maxCoeff());
        CHECK((unwrapped(s, st, i) - x).cwiseAbs().maxCoeff() < 1e-12 * scale);
        CHECK((st.velocity[i] - v).cwiseAbs().maxCoeff() < 1e-12 * std::max(1.0, v.norm()));
        if (s.box.defined) {
            for (int a = 0; a < D; ++a) {
                CHECK(st.position[i][a] >= s.box.lower[a]);
                CHECK(st.position[i][a] < s.box.upper[a]);
            }
        }
        if constexpr (D == 2) {
            CHECK(st.orientation[i] ==
                  Approx(s.initial.orientation[i] + s.initial.angular_velocity[i] * t)
                      .epsilon(1e-12));
        } else {
            const Vec<3> w = s.initial.angular_velocity[i];
            const Eigen::Quaterniond q =
                Eigen::Quaterniond(Eigen::AngleAxisd(w.norm() * t, w.normalized())) *
                s.initial.orientation[i];
            // q and −q are the same rotation.
            CHECK(std::min((st.orientation[i].coeffs() - q.coeffs()).norm(),
                           (st.orientation[i].coeffs() + q.coeffs()).norm()) < 1e-12);
        }
        CHECK(st.angular_velocity[i] == s.initial.angular_velocity[i]);
    }
}

template <int D>
void free_flight_case(bool periodic) {
    const Scene<D> s = random_scene<D>(D * 10 + periodic, periodic);
    FreeFlight<D> method(s);
    State<D> st = s.initial;
    method.start(st);
    for (int k = 1; k <= 30; ++k) {
        method.advance(st, 0.1 * k);
        CHECK(st.time == 0.1 * k);
        check_against_parabola(s, st);
    }
    CHECK(method.steps() == 30);
}

} // namespace

TEST_CASE("free flight follows the exact parabola (2D, 3D, periodic or not)", "[solvers][free]") {
    free_flight_case<2>(false);
    free_flight_case<2>(true);
    free_flight_case<3>(false);
    free_flight_case<3>(true);
}

TEST_CASE("fixed grains keep their imposed motion under gravity", "[solvers][free]") {
    Scene<2> s;
    s.duration = 1.0;
    s.output_interval = 0.5;
    s.gravity = Vec<2>(0.0, -9.81);
    add_grain<2>(s, Vec<2>(0.0, 0.0), Vec<2>(1.0, 0.0), 1.0, 1.0, /*angular_velocity=*/2.0,
                 /*orientation=*/0.0, /*fixed=*/true);
    add_grain<2>(s, Vec<2>(0.0, 5.0), Vec<2>(1.0, 0.0), 1.0, 1.0);
    FreeFlight<2> method(s);
    State<2> st = s.initial;
    method.advance(st, 0.5);
    CHECK(st.position[0] == Vec<2>(0.5, 0.0));
    CHECK(st.velocity[0] == Vec<2>(1.0, 0.0));
    CHECK(st.orientation[0] == 1.0);
    CHECK(st.velocity[1].y() == Approx(-9.81 * 0.5));
}

TEST_CASE("free flight moves walls with their imposed velocity", "[solvers][free]") {
    Scene<2> s;
    s.duration = 1.0;
    s.output_interval = 0.5;
    Wall<2> w;
    w.point = Vec<2>(0.0, -1.0);
    w.normal = Vec<2>::UnitY();
    w.velocity = Vec<2>(0.5, 2.0);
    s.walls.push_back(w);
    s.initial.wall_point.push_back(w.point);
    FreeFlight<2> method(s);
    State<2> st = s.initial;
    method.advance(st, 0.75);
    CHECK(st.wall_point[0].isApprox(Vec<2>(0.375, 0.5), 1e-15));
    CHECK(method.ignored_inputs().size() == 2);
}

TEST_CASE("validation/free_flight: every frame of the HDF5 file on the exact parabola",
          "[solvers][free][validation]") {
    const AnyScene any = read_scene_file(std::filesystem::path(GRAINS_SOURCE_DIR) /
                                         "validation/free_flight/parabola.toml");
    const Scene<3>& scene = std::get<Scene<3>>(any);
    FreeFlight<3> method(scene);
    RunOptions options;
    options.output = std::filesystem::temp_directory_path() /
                     ("grains_parabola_" + std::to_string(getpid()) + ".h5");
    const RunResult<3> result = run<3>(scene, method, options);
    REQUIRE_FALSE(result.summary.failed);
    RunReader reader(options.output);
    REQUIRE(reader.frame_count() == 41);
    for (std::size_t k = 0; k < reader.frame_count(); ++k) {
        const State<3> state = reader.read_state<3>(k);
        CHECK(state.time == Approx(0.05 * k).epsilon(1e-15));
        check_against_parabola(scene, state);
    }
    // The grain thrown along −x at 12.5 crossed the periodic boundary: its image counter says so.
    CHECK(result.state.image[1].x() < 0);
    std::filesystem::remove(options.output);
    std::filesystem::remove(std::filesystem::path(options.output).replace_extension(".xdmf"));
}
