// ed's renumbering of its grains along a Morton curve (solvers/ed/ed_renumber.cpp): invisible
// from outside. With and without it (and renumbering every n events, far more often than the
// default) the same scene gives bitwise the same states, counts, per-grain collisions, frame
// collisions and failure messages, all in the scene's indices; the engine's numbering is a
// permutation, consistent with its cells and lists, and in Morton order after the start.
#include "core/errors.hpp"
#include "core/run_loop.hpp"
#include "problems/gas/granular_gas.hpp"
#include "solvers/ed/event_driven.hpp"

#include <catch2/catch.hpp>

#include <random>
#include <set>
#include <vector>

using namespace grains;

namespace {

template <int D>
struct Outcome {
    State<D> state;
    ed::EdCounts counts;
    std::vector<std::uint32_t> collisions; // per grain, scene order
    FrameContacts<D> contacts;
    std::vector<double> series;
    std::uint64_t renumberings = 0;
};

template <int D>
Outcome<D> run_ed(Scene<D> s, std::int64_t renumber_every, double until, int intervals) {
    s.ed.renumber_every = renumber_every;
    EventDriven<D> ed(s);
    Outcome<D> out;
    out.state = s.initial;
    ed.start(out.state);
    for (int k = 1; k <= intervals; ++k) {
        ed.advance(out.state, until * k / intervals);
    }
    out.counts = ed.engine().counts();
    FrameGrainCounts counts;
    ed.grain_counts(counts);
    REQUIRE(counts.size() == 1);
    out.collisions = counts[0].values;
    ed.contacts(out.state, out.contacts);
    out.series.resize(ed.series_names().size());
    ed.series_values(out.series);
    out.renumberings = ed.engine().renumberings();
    return out;
}

bool same_orientation(double a, double b) {
    return a == b;
}
bool same_orientation(const Eigen::Quaterniond& a, const Eigen::Quaterniond& b) {
    return a.coeffs() == b.coeffs();
}

template <int D>
void check_identical(const Outcome<D>& a, const Outcome<D>& b) {
    REQUIRE(a.counts.collisions > 5 * a.state.size()); // enough for chaos to show any difference
    CHECK(a.counts.events == b.counts.events);
    CHECK(a.counts.collisions == b.counts.collisions);
    CHECK(a.counts.wall_collisions == b.counts.wall_collisions);
    CHECK(a.counts.tc_elastic == b.counts.tc_elastic);
    CHECK(a.counts.stale == b.counts.stale);
    CHECK(a.counts.crossings == b.counts.crossings);
    CHECK(a.counts.rebuilds == b.counts.rebuilds);
    CHECK(a.state.position == b.state.position); // bitwise
    CHECK(a.state.velocity == b.state.velocity);
    CHECK(a.state.angular_velocity == b.state.angular_velocity);
    CHECK(a.state.image == b.state.image);
    bool orientations = true;
    for (std::size_t i = 0; i < a.state.size(); ++i) {
        orientations =
            orientations && same_orientation(a.state.orientation[i], b.state.orientation[i]);
    }
    CHECK(orientations);
    CHECK(a.collisions == b.collisions);
    CHECK(a.contacts.i == b.contacts.i);
    CHECK(a.contacts.j == b.contacts.j);
    CHECK(a.contacts.shift == b.contacts.shift);
    CHECK(a.contacts.normal == b.contacts.normal);
    CHECK(a.contacts.force == b.contacts.force);
    CHECK(a.contacts.status == b.contacts.status);
    for (std::size_t k = 0; k < a.series.size(); ++k) {
        CHECK((a.series[k] == b.series[k] || (std::isnan(a.series[k]) && std::isnan(b.series[k]))));
    }
}

template <int D>
void check_renumbering_is_invisible(const Scene<D>& s, double until) {
    const Outcome<D> plain = run_ed<D>(s, 0, until, 3);
    const Outcome<D> often = run_ed<D>(s, 1, until, 3);
    const Outcome<D> usual = run_ed<D>(s, 50, until, 3);
    CHECK(plain.renumberings == 0);
    // Every n events: at the start, then about once per event a grain.
    CHECK(often.renumberings ==
          1 + plain.counts.events / static_cast<std::uint64_t>(s.grain_count()));
    CHECK(usual.renumberings >= 1);
    check_identical(plain, often);
    check_identical(plain, usual);
}

// Grains under gravity between a floor and fixed grains, periodic along x, inelastic, rough, with
// the TC model: walls, fixed grains, gravity and the cell lists.
Scene<2> pile() {
    Scene<2> s;
    s.duration = 1.5;
    s.output_interval = 0.5;
    s.gravity = Vec<2>(0.0, -9.81);
    s.law.restitution = 0.8;
    s.law.friction = 0.3;
    s.law.tangential_restitution = 0.2;
    s.ed.tc = 1e-3;
    s.box.defined = true;
    s.box.lower = Vec<2>(0.0, 0.0);
    s.box.upper = Vec<2>(16.0, 40.0);
    s.box.periodic = {true, false};
    Wall<2> floor;
    floor.point = Vec<2>(0.0, 0.0);
    floor.normal = Vec<2>(0.0, 1.0);
    s.walls.push_back(floor);
    s.initial.wall_point.push_back(floor.point);
    std::mt19937_64 rng(7);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    for (int k = 0; k < 8; ++k) {
        add_grain<2>(s, Vec<2>(2.0 * k + 1.0, 0.5), Vec<2>::Zero(), 1.0, 1.0, 0.0, 0.0,
                     /*fixed=*/true);
    }
    // Scene indices from the top down, so that the engine's (bottom-up) order differs.
    for (int row = 19; row >= 0; --row) {
        for (int col = 0; col < 12; ++col) {
            const Vec<2> x(1.3 * col + 0.6 + 0.1 * u(rng), 2.0 + 1.5 * row);
            add_grain<2>(s, x, Vec<2>(4.0 * u(rng), 4.0 * u(rng)), 0.8 + 0.2 * std::abs(u(rng)),
                         1.0, 3.0 * u(rng));
        }
    }
    return s;
}

} // namespace

TEST_CASE("renumbering leaves the trajectory bitwise the same", "[solvers][ed][renumber]") {
    SECTION("3D, neighbour lists, dense rough inelastic gas") {
        GasSpec spec;
        spec.grains = 500;
        spec.solid_fraction = 0.45;
        Scene<3> s = granular_gas<3>(spec);
        s.law.restitution = 0.95;
        s.law.friction = 0.3;
        s.law.tangential_restitution = 0.4;
        REQUIRE(make_ed_model(s).lists);
        check_renumbering_is_invisible(s, 0.6);
    }
    SECTION("3D, cell lists") {
        GasSpec spec;
        spec.grains = 400;
        spec.solid_fraction = 0.25;
        Scene<3> s = granular_gas<3>(spec);
        REQUIRE_FALSE(make_ed_model(s).lists);
        check_renumbering_is_invisible(s, 1.0);
    }
    SECTION("2D, walls, fixed grains, gravity") {
        const Scene<2> s = pile();
        check_renumbering_is_invisible(s, 1.5);
    }
}

TEST_CASE("the engine's numbering: a permutation, in Morton order, consistent with cells and lists",
          "[solvers][ed][renumber]") {
    GasSpec spec;
    spec.grains = 1000;
    spec.solid_fraction = 0.45;
    Scene<3> s = granular_gas<3>(spec);
    s.ed.renumber_every = 3;
    EventDriven<3> ed(s);
    State<3> st = s.initial;
    ed.start(st);
    const ed::EdEngine<3>& engine = ed.engine();
    const auto n = static_cast<std::uint32_t>(s.grain_count());
    REQUIRE(engine.renumberings() == 1);
    // Right after the start: cells in Morton order, grains of one cell in scene order; the
    // lattice's own order (x fastest) is not that, so the numbering did change.
    std::size_t moved = 0;
    for (std::uint32_t k = 0; k + 1 < n; ++k) {
        const std::uint64_t a = engine.grid().morton_key(engine.grid().cell(k));
        const std::uint64_t b = engine.grid().morton_key(engine.grid().cell(k + 1));
        CHECK((a < b || (a == b && engine.scene_index(k) < engine.scene_index(k + 1))));
        moved += engine.scene_index(k) != k;
    }
    CHECK(moved > n / 2);
    auto check_consistent = [&] {
        std::set<std::uint32_t> seen;
        for (std::uint32_t k = 0; k < n; ++k) {
            seen.insert(engine.scene_index(k));
            REQUIRE(engine.engine_index(engine.scene_index(k)) == k);
        }
        REQUIRE(seen.size() == n);
        REQUIRE(*seen.rbegin() == n - 1);
        // Every grain in its cell's list, once; the lists symmetric.
        std::vector<int> listed(n, 0);
        for (std::uint32_t c = 0; c < engine.grid().cell_count(); ++c) {
            for (std::uint32_t k = engine.grid().first(c); k != ed::CellGrid<3>::empty;
                 k = engine.grid().next(k)) {
                REQUIRE(engine.grid().cell(k) == c);
                ++listed[k];
            }
        }
        CHECK(std::count(listed.begin(), listed.end(), 1) == static_cast<std::ptrdiff_t>(n));
        const ed::NeighbourLists& lists = engine.lists();
        std::size_t asymmetric = 0;
        for (std::uint32_t k = 0; k < n; ++k) {
            for (const std::uint32_t* e = lists.begin(k); e != lists.end(k); ++e) {
                const std::uint32_t j = ed::NeighbourLists::grain_of(*e);
                const std::uint32_t* back =
                    std::find_if(lists.begin(j), lists.end(j), [&](std::uint32_t f) {
                        return ed::NeighbourLists::grain_of(f) == k;
                    });
                asymmetric += back == lists.end(j);
            }
        }
        CHECK(asymmetric == 0);
    };
    check_consistent();
    ed.advance(st, 0.5);
    CHECK(engine.renumberings() > 3);
    check_consistent();
    // Collisions per grain in the scene's order: their sum is twice the collisions.
    std::uint64_t total = 0;
    for (std::uint32_t g = 0; g < n; ++g) {
        total += engine.collisions_of(g);
    }
    CHECK(total == 2 * engine.counts().collisions);
}

TEST_CASE("failure messages name the scene's grains whatever the numbering",
          "[solvers][ed][renumber]") {
    // A ball bouncing to rest on a floor (inelastic collapse, no TC model) beside a fixed grain
    // further down and left, which the Morton order numbers first: inside the engine the ball is
    // grain 1, in the scene and in the message grain 0.
    Scene<2> s;
    s.duration = 12.0;
    s.output_interval = 0.5;
    s.gravity = Vec<2>(0.0, -9.81);
    s.law.restitution = 0.8;
    Wall<2> floor;
    floor.point = Vec<2>(0.0, 0.0);
    floor.normal = Vec<2>(0.0, 1.0);
    s.walls.push_back(floor);
    s.initial.wall_point.push_back(floor.point);
    add_grain<2>(s, Vec<2>(10.0, 1.5), Vec<2>::Zero(), 1.0, 1.0);
    add_grain<2>(s, Vec<2>(0.0, 0.7), Vec<2>::Zero(), 1.0, 1.0, 0.0, 0.0, /*fixed=*/true);
    std::vector<std::string> messages;
    for (std::int64_t every : {0, 1}) {
        Scene<2> c = s;
        c.ed.renumber_every = every;
        EventDriven<2> ed(c);
        const RunResult<2> result = run<2>(c, ed, RunOptions{});
        REQUIRE(result.summary.failed);
        messages.push_back(result.summary.failure);
        if (every > 0) {
            CHECK(ed.engine().scene_index(0) == 1);
        }
    }
    CHECK(messages[0] == messages[1]);
    CHECK(messages[1].find("inelastic collapse") != std::string::npos);
    CHECK(messages[1].find("grain 0 had") != std::string::npos);
    CHECK(messages[1].find("grain 0, wall 0") != std::string::npos);
}
