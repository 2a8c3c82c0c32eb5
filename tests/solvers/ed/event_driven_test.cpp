// The ed method on scenes with exact answers: free flight with wrapping, head-on and oblique
// rough collisions (through periodic images), walls and fixed grains in imposed motion, a ball on
// a fixed grain under gravity (degree-4 event times); determinism, the two neighbour modes,
// outputs (series, frame collisions, collisions per grain), refusals and the watchdog.
#include "core/errors.hpp"
#include "core/observables.hpp"
#include "core/run_loop.hpp"
#include "core/run_reader.hpp"
#include "problems/gas/granular_gas.hpp"
#include "solvers/ed/event_driven.hpp"
#include "solvers/registry.hpp"
#include "tests/support/unwrapped.hpp"

#include <catch2/catch.hpp>

#include <cmath>
#include <filesystem>
#include <random>
#include <unistd.h>

using namespace grains;

using grains::test::unwrapped;

namespace {

template <int D>
Scene<D> empty_scene(double duration, double interval) {
    Scene<D> s;
    s.duration = duration;
    s.output_interval = interval;
    return s;
}

template <int D>
void periodic_box(Scene<D>& s, double lower, double upper) {
    s.box.defined = true;
    s.box.lower = Vec<D>::Constant(lower);
    s.box.upper = Vec<D>::Constant(upper);
    s.box.periodic.fill(true);
}

template <int D>
void set_mode(Scene<D>& s, bool lists) {
    s.ed.neighbours = lists ? EdNeighbours::lists : EdNeighbours::cells;
}

std::filesystem::path scratch(const std::string& name) {
    const std::filesystem::path dir =
        std::filesystem::temp_directory_path() / ("grains_ed_test_" + std::to_string(getpid()));
    std::filesystem::create_directories(dir);
    return dir / name;
}

template <int D>
void check_free_flight(bool lists) {
    // Grains of equal velocities never meet: ed must be exact free flight, through many cell
    // crossings or list rebuilds, periodic wraps, and (lists) degree-4 shell exits under gravity.
    Scene<D> s = empty_scene<D>(3.0, 0.25);
    periodic_box<D>(s, -2.0, 3.0);
    for (int a = 0; a < D; ++a) {
        s.gravity[a] = a == 1 ? -9.81 : 0.7 * (a + 1);
    }
    std::mt19937_64 rng(D);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    Vec<D> v;
    for (int a = 0; a < D; ++a) {
        v[a] = 3.0 * u(rng);
    }
    for (int k = 0; k < 4; ++k) {
        for (int m = 0; m < 4; ++m) {
            Vec<D> x = Vec<D>::Constant(-1.9);
            x[0] += 1.2 * k;
            x[1] += 1.2 * m;
            Spin<D> w = zero_spin<D>();
            if constexpr (D == 2) {
                w = u(rng);
            } else {
                w = Vec<3>(u(rng), u(rng), u(rng));
            }
            add_grain<D>(s, x, v, 0.3 + 0.1 * u(rng), 1.0, w);
        }
    }
    set_mode(s, lists);
    EventDriven<D> ed(s);
    State<D> st = s.initial;
    ed.start(st);
    for (double t = 0.25; t <= 3.0 + 1e-12; t += 0.25) {
        ed.advance(st, t);
        for (std::size_t i = 0; i < st.size(); ++i) {
            const Vec<D> x = s.initial.position[i] + v * t + 0.5 * s.gravity * t * t;
            const double scale = std::max(1.0, x.cwiseAbs().maxCoeff());
            // Each event adds a round-off of the position's size: 10⁻¹³ after ~10² events.
            CHECK((unwrapped(s, st, i) - x).cwiseAbs().maxCoeff() < 1e-12 * scale);
            CHECK((st.velocity[i] - (v + s.gravity * t)).norm() < 1e-12 * scale);
            for (int a = 0; a < D; ++a) {
                CHECK(st.position[i][a] >= s.box.lower[a]);
                CHECK(st.position[i][a] < s.box.upper[a]);
            }
        }
    }
    CHECK(ed.engine().counts().collisions == 0);
    CHECK((lists ? ed.engine().counts().rebuilds : ed.engine().counts().crossings) > 100);
}

} // namespace

TEST_CASE("without collisions ed is exact free flight, wrapped", "[solvers][ed]") {
    SECTION("2D cells") {
        check_free_flight<2>(false);
    }
    SECTION("2D lists") {
        check_free_flight<2>(true);
    }
    SECTION("3D cells") {
        check_free_flight<3>(false);
    }
    SECTION("3D lists") {
        check_free_flight<3>(true);
    }
}

TEST_CASE("an oblique rough collision through a periodic image, at the exact time",
          "[solvers][ed]") {
    for (bool lists : {false, true}) {
        Scene<3> s = empty_scene<3>(1.0, 0.5);
        periodic_box<3>(s, 0.0, 4.0);
        s.law.restitution = 0.7;
        s.law.tangential_restitution = 0.4;
        s.law.friction = 0.3;
        // Grain 0 near the upper x face, grain 1 near the lower one: they meet across it.
        const Vec<3> x0(3.5, 2.0, 2.0), x1(0.6, 2.3, 1.9), v0(1.5, 0.2, -0.1), v1(-1.0, 0.0, 0.3);
        add_grain<3>(s, x0, v0, 1.0, 1.0, Vec<3>(0.0, 4.0, -1.0));
        add_grain<3>(s, x1, v1, 0.8, 2.0, Vec<3>(2.0, 0.0, 0.0));
        set_mode(s, lists);
        // Expected: contact when |ℓ0 + u t| = σ, ℓ0 = x1 + L x̂ − x0.
        const Vec<3> l0 = x1 + Vec<3>(4.0, 0.0, 0.0) - x0, u = v1 - v0;
        const double sigma = 0.9;
        const double b = l0.dot(u), c = l0.squaredNorm() - sigma * sigma;
        const double tc = (-b - std::sqrt(b * b - u.squaredNorm() * c)) / u.squaredNorm();
        REQUIRE(tc > 0.0);
        REQUIRE(tc < 0.5);
        const Vec<3> n = (l0 + u * tc).normalized();
        ed::ImpactBody<3> bi{v0, s.initial.angular_velocity[0], 1 / s.grains.mass[0],
                             1 / s.grains.inertia[0], 0.5};
        ed::ImpactBody<3> bj{v1, s.initial.angular_velocity[1], 1 / s.grains.mass[1],
                             1 / s.grains.inertia[1], 0.4};
        const ed::Impact<3> impact = ed::collision_impulse<3>(
            n, u.dot(n), bi, bj, {s.law.restitution, s.law.tangential_restitution, 0.3});
        ed::apply_impulse<3>(n, impact, bi, bj);

        EventDriven<3> ed(s);
        State<3> st = s.initial;
        ed.start(st);
        ed.advance(st, 0.5);
        REQUIRE(ed.engine().counts().collisions == 1);
        CHECK((st.velocity[0] - bi.v).norm() < 1e-13);
        CHECK((st.velocity[1] - bj.v).norm() < 1e-13);
        CHECK((st.angular_velocity[0] - bi.w).norm() < 1e-12);
        CHECK((st.angular_velocity[1] - bj.w).norm() < 1e-12);
        const Vec<3> expected0 = x0 + v0 * tc + bi.v * (0.5 - tc);
        const Vec<3> expected1 = x1 + v1 * tc + bj.v * (0.5 - tc);
        CHECK((unwrapped(s, st, 0) - expected0).norm() < 1e-12);
        CHECK((unwrapped(s, st, 1) - expected1).norm() < 1e-12);
        // Momentum conserved; energy lost = 𝒟 (the dissipated_energy series).
        const Vec<3> p = s.grains.mass[0] * st.velocity[0] + s.grains.mass[1] * st.velocity[1];
        CHECK((p - s.grains.mass[0] * v0 - s.grains.mass[1] * v1).norm() < 1e-13);
        CHECK(kinetic_energy(s, s.initial) - kinetic_energy(s, st) ==
              Approx(ed.engine().dissipated_energy()).epsilon(1e-12));
        CHECK(impact.sliding == false); // this geometry sticks (both branches: ed_collision_test)
    }
}

TEST_CASE("walls and fixed grains in imposed motion: reflection and boundary work",
          "[solvers][ed]") {
    SECTION("an elastic piston: v' = 2 V − v") {
        Scene<2> s = empty_scene<2>(1.0, 0.5);
        s.law.restitution = 1.0;
        Wall<2> piston;
        piston.point = Vec<2>(-1.0, 0.0);
        piston.normal = Vec<2>(1.0, 0.0);
        piston.velocity = Vec<2>(2.0, 0.0);
        s.walls.push_back(piston);
        s.initial.wall_point.push_back(piston.point);
        add_grain<2>(s, Vec<2>(0.5, 0.0), Vec<2>(-1.0, 0.3), 1.0, 1.0);
        EventDriven<2> ed(s);
        State<2> st = s.initial;
        ed.start(st);
        ed.advance(st, 0.5);
        // Gap 1 closing at 3: contact at t = 1/3, then v = (2·2 − (−1), 0.3) = (5, 0.3).
        CHECK(st.velocity[0].x() == Approx(5.0).epsilon(1e-14));
        CHECK(st.velocity[0].y() == 0.3);
        CHECK(st.position[0].x() == Approx(0.5 - 1.0 / 3 + 5.0 * (0.5 - 1.0 / 3)).epsilon(1e-13));
        const double gained = kinetic_energy(s, st) - kinetic_energy(s, s.initial);
        CHECK(ed.engine().boundary_work() == Approx(gained).epsilon(1e-13));
        CHECK(st.wall_point[0].x() == Approx(0.0).margin(1e-15));
    }
    SECTION("a moving fixed grain (infinite mass) knocks a free one") {
        Scene<3> s = empty_scene<3>(1.0, 1.0);
        s.law.restitution = 0.5;
        add_grain<3>(s, Vec<3>(0.0, 0.0, 0.0), Vec<3>(1.0, 0.0, 0.0), 1.0, 1.0, Vec<3>::Zero(),
                     Eigen::Quaterniond::Identity(), /*fixed=*/true);
        add_grain<3>(s, Vec<3>(2.0, 0.0, 0.0), Vec<3>::Zero(), 1.0, 3.0);
        EventDriven<3> ed(s);
        State<3> st = s.initial;
        ed.start(st);
        ed.advance(st, 1.0);
        // Contact at t = 1; the fixed grain keeps its velocity, the free one leaves at
        // (1 + e) · 1 = 1.5.
        REQUIRE(ed.engine().counts().collisions == 1);
        CHECK(st.velocity[0] == Vec<3>(1.0, 0.0, 0.0));
        CHECK(st.velocity[1].x() == Approx(1.5).epsilon(1e-14));
        CHECK(ed.engine().collisions_of(0) == 0); // fixed grains keep their counter
        CHECK(ed.engine().collisions_of(1) == 1);
        // The boundary's work equals the grain's energy gain plus what was dissipated.
        const double gained = kinetic_energy(s, st) - kinetic_energy(s, s.initial);
        CHECK(ed.engine().boundary_work() ==
              Approx(gained + ed.engine().dissipated_energy()).epsilon(1e-13));
    }
}

TEST_CASE("a ball bouncing on a fixed grain under gravity (degree-4 event times)",
          "[solvers][ed]") {
    for (bool lists : {false, true}) {
        Scene<2> s = empty_scene<2>(5.0, 0.5);
        s.gravity = Vec<2>(0.0, -9.81);
        s.law.restitution = 0.8;
        add_grain<2>(s, Vec<2>(0.0, 0.0), Vec<2>::Zero(), 1.0, 1.0, 0.0, 0.0, /*fixed=*/true);
        add_grain<2>(s, Vec<2>(0.0, 2.0), Vec<2>::Zero(), 1.0, 1.0);
        set_mode(s, lists);
        EventDriven<2> ed(s);
        State<2> st = s.initial;
        ed.start(st);
        const double g = 9.81, e = 0.8, h0 = 1.0;
        const double v1 = std::sqrt(2 * g * h0);
        double impact = std::sqrt(2 * h0 / g);
        for (int k = 1; k <= 8; ++k) {
            const double vk = std::pow(e, k) * v1;
            ed.advance(st, impact + vk / g);
            CHECK(st.position[1].y() - 1.0 == Approx(std::pow(e, 2 * k) * h0).epsilon(1e-9));
            CHECK(st.position[1].x() == 0.0);
            impact += 2 * vk / g;
        }
        CHECK(st.position[0] == Vec<2>::Zero());
    }
}

TEST_CASE("same scene, same events; cell lists and neighbour lists agree", "[solvers][ed]") {
    GasSpec spec;
    spec.grains = 400;
    spec.solid_fraction = 0.3;
    Scene<3> s = granular_gas<3>(spec);
    s.law.restitution = 0.9;
    s.law.friction = 0.2;
    s.law.tangential_restitution = 0.3;
    auto run_to = [&](bool lists, double t) {
        Scene<3> c = s;
        set_mode(c, lists);
        EventDriven<3> ed(c);
        State<3> st = c.initial;
        ed.start(st);
        ed.advance(st, t);
        return std::make_pair(st, ed.engine().counts());
    };
    const auto [a, ca] = run_to(true, 1.0);
    const auto [b, cb] = run_to(true, 1.0);
    CHECK(ca.events == cb.events);
    CHECK(a.position == b.position); // bitwise
    CHECK(a.velocity == b.velocity);
    CHECK(a.angular_velocity == b.angular_velocity);
    // The two modes take the same collisions in the same order; their positions differ by the
    // round-off of different clock updates, which chaos amplifies: compared over a short run.
    const auto [c, cc] = run_to(false, 0.3);
    const auto [d, cd] = run_to(true, 0.3);
    REQUIRE(cc.collisions > 2 * spec.grains);
    CHECK(cc.collisions == cd.collisions);
    double worst = 0.0;
    for (std::size_t i = 0; i < c.size(); ++i) {
        worst = std::max(worst, (c.velocity[i] - d.velocity[i]).norm());
    }
    CHECK(worst < 1e-6);
}

TEST_CASE("ed refuses overlapping grains and names md's key", "[solvers][ed]") {
    Scene<2> s = empty_scene<2>(1.0, 0.5);
    add_grain<2>(s, Vec<2>(0.0, 0.0), Vec<2>::Zero(), 1.0, 1.0);
    add_grain<2>(s, Vec<2>(0.9, 0.0), Vec<2>::Zero(), 1.0, 1.0);
    try {
        make_method<2>("ed", s);
        FAIL("no error");
    } catch (const SceneError& e) {
        const std::string m = e.what();
        CHECK(m.find("ed: 1 overlap at t = 0: grain 0 and grain 1 by 0.1") == 0);
        CHECK(m.find("[md] allow_initial_overlap = true") != std::string::npos);
    }
    // Touching exactly is not an overlap: the pair collides at once if it approaches.
    Scene<2> t = empty_scene<2>(1.0, 0.5);
    add_grain<2>(t, Vec<2>(0.0, 0.0), Vec<2>(1.0, 0.0), 1.0, 1.0);
    add_grain<2>(t, Vec<2>(1.0, 0.0), Vec<2>(-1.0, 0.0), 1.0, 1.0);
    EventDriven<2> ed(t);
    State<2> st = t.initial;
    ed.start(st);
    ed.advance(st, 0.5);
    CHECK(st.velocity[0].x() == Approx(-1.0));
    CHECK(st.position[0].x() == Approx(-0.5));
}

TEST_CASE("ed reports what it ignores and its series", "[solvers][ed]") {
    Scene<2> s = empty_scene<2>(1.0, 0.5);
    s.law.kn = 1e5;
    s.law.cohesion = 2.0;
    add_grain<2>(s, Vec<2>(0.0, 0.0), Vec<2>::Zero(), 1.0, 1.0);
    const auto method = make_method<2>("ed", s);
    const std::vector<std::string> ignored = method->ignored_inputs();
    REQUIRE(ignored.size() == 2);
    CHECK(ignored[0].find("[law] kn, kt") == 0);
    CHECK(ignored[1].find("[law] cohesion:") == 0);
    // cd's attraction of rigid grains has no place in ed's instantaneous collisions either.
    s.law.cohesion_force = 1.0;
    s.law.cohesion_range = 0.01;
    const std::vector<std::string> with_rigid = make_method<2>("ed", s)->ignored_inputs();
    REQUIRE(with_rigid.size() == 3);
    CHECK(with_rigid[2].find("[law] cohesion_force, cohesion_range") == 0);
    CHECK(describe_timestep<2>("ed", s).find("none: event-driven") == 0);
    s.ed.tc = 1e-4;
    CHECK(describe_timestep<2>("ed", s).find("TC model t_c = 0.0001") != std::string::npos);
}

TEST_CASE("run file: ed's series and its frames' collisions", "[solvers][ed]") {
    GasSpec spec;
    spec.grains = 300;
    spec.solid_fraction = 0.2;
    Scene<2> s = granular_gas<2>(spec);
    s.duration = 2.0;
    s.output_interval = 0.5;
    s.law.restitution = 0.8;
    s.law.friction = 0.4;
    s.ed.frame_collisions = 50;
    const std::filesystem::path file = scratch("gas.h5");
    EventDriven<2> ed(s);
    const RunResult<2> result = run<2>(s, ed, RunOptions{file, {}});
    REQUIRE_FALSE(result.summary.failed);
    RunReader reader(file);
    CHECK(reader.method() == "ed");
    CHECK(reader.frame_count() == 5);
    const std::vector<std::string> names = reader.series_names();
    for (const char* name : {"events", "collisions", "wall_collisions", "tc_elastic_collisions",
                             "collisions_per_grain", "virial_pressure", "dissipated_energy",
                             "boundary_work", "energy_balance"}) {
        CHECK(std::find(names.begin(), names.end(), name) != names.end());
    }
    const std::vector<double> pressure = reader.read_series("virial_pressure");
    CHECK(std::isnan(pressure[0])); // no interval before the first frame
    for (std::size_t k = 1; k < pressure.size(); ++k) {
        CHECK(pressure[k] > 0.0);
    }
    const std::vector<double> balance = reader.read_series("energy_balance");
    for (double b : balance) {
        CHECK(b == Approx(balance[0]).epsilon(1e-12));
    }
    const std::vector<double> collisions = reader.read_series("collisions");
    const std::vector<double> per_grain = reader.read_series("collisions_per_grain");
    CHECK(per_grain.back() == Approx(2 * collisions.back() / 300.0));
    // A frame keeps the last 50 collisions of its interval: repulsive impulses per unit time.
    REQUIRE(collisions[1] < 50);
    CHECK(reader.read_contacts<2>(1).size() == static_cast<std::size_t>(collisions[1]));
    REQUIRE(collisions[4] - collisions[3] > 50);
    const FrameContacts<2> c = reader.read_contacts<2>(4);
    REQUIRE(c.size() == 50);
    for (std::size_t k = 0; k < c.size(); ++k) {
        CHECK(c.force[k].dot(c.normal[k]) > 0.0);
        CHECK(std::abs(c.normal[k].norm() - 1.0) < 1e-14);
        CHECK((c.status[k] == 1 || c.status[k] == 2));
        CHECK(c.j[k] < 300u);
    }
    CHECK(reader.read_contacts<2>(0).size() == 0);
    // Collisions per grain in every frame: none at first, never fewer later, twice the
    // collisions in all (no walls), each grain's own count at the end, in the scene's order.
    std::vector<std::uint32_t> before(300, 0);
    for (std::size_t f = 0; f < reader.frame_count(); ++f) {
        CHECK(reader.grain_count_names(f) == std::vector<std::string>{"collisions"});
        const std::vector<std::uint32_t> per = reader.read_grain_counts(f, "collisions");
        REQUIRE(per.size() == 300);
        std::uint64_t total = 0;
        for (std::size_t g = 0; g < per.size(); ++g) {
            CHECK(per[g] >= before[g]);
            CHECK((f > 0 || per[g] == 0));
            total += per[g];
        }
        CHECK(total == 2 * static_cast<std::uint64_t>(collisions[f]));
        before = per;
    }
    for (std::uint32_t g = 0; g < 300; ++g) {
        CHECK(before[g] == ed.engine().collisions_of(g));
    }
    // The grains of the last frame's collisions: each collided at least as often as it appears.
    std::vector<std::uint32_t> seen(300, 0);
    for (std::size_t k = 0; k < c.size(); ++k) {
        ++seen[c.i[k]];
        ++seen[c.j[k]];
    }
    const std::vector<std::uint32_t> last = reader.read_grain_counts(4, "collisions");
    const std::vector<std::uint32_t> previous = reader.read_grain_counts(3, "collisions");
    for (std::uint32_t g = 0; g < 300; ++g) {
        CHECK(last[g] - previous[g] >= seen[g]);
    }
    CHECK_THROWS_AS(reader.read_grain_counts(1, "position"), RunFileError);
    CHECK_THROWS_AS(reader.read_grain_counts(1, "contacts/i"), RunFileError);
    CHECK_THROWS_AS(reader.read_grain_counts(1, "bounces"), RunFileError);
}

TEST_CASE("the event watchdog stops a run that takes too many events", "[solvers][ed]") {
    GasSpec spec;
    spec.grains = 100;
    spec.solid_fraction = 0.3;
    Scene<2> s = granular_gas<2>(spec);
    s.ed.max_events_per_interval = 100; // fewer than the first interval takes
    EventDriven<2> ed(s);
    const RunResult<2> result = run<2>(s, ed, RunOptions{});
    REQUIRE(result.summary.failed);
    CHECK(result.summary.failure.find("more than 100 events in the output interval") == 4);
    CHECK(result.summary.failure.find("[ed] max_events_per_interval") != std::string::npos);
    CHECK(result.summary.frames == 2); // t = 0, and the state where it stopped
}
