// validation/md/determinism: md gives bitwise the same run with 1 and 2 OpenMP threads, on
// scenes above its parallel threshold (2048 grains, solvers/md/molecular_dynamics.cpp), in C++
// and through the command line (validation/md/determinism/README.md).
#include "tests/solvers/md/md_validation_support.hpp"
#include "tests/support/same_bits.hpp"

#include "core/run_reader.hpp"

#include <algorithm>
#include <cstring>
#include <omp.h>
#include <random>

using namespace grains;
using namespace grains::md_validation;

namespace {

// Sets the OpenMP thread count for a scope and puts the previous one back.
class ThreadCount {
  public:
    explicit ThreadCount(int threads) : previous_(omp_get_max_threads()) {
        omp_set_num_threads(threads);
    }
    ~ThreadCount() { omp_set_num_threads(previous_); }
    ThreadCount(const ThreadCount&) = delete;
    ThreadCount& operator=(const ThreadCount&) = delete;

  private:
    int previous_;
};

using test::same_bits;
using test::same_state;

// 2197 polydisperse Hertz–Mindlin spheres (d in [0.8, 1.2]) on a lattice of spacing 1.22, with
// random velocities and spins, friction and damping, periodic along x and y, a fixed floor and
// a moving lid, the bottom layer fixed, gravity: the 3D counterpart of mixed_2d.toml.
Scene<3> mixed_3d_scene() {
    constexpr int side = 13;
    constexpr double spacing = 1.22;
    Scene<3> s;
    s.gravity = Vec<3>(0.0, 0.0, -1.0);
    s.law.normal = NormalLaw::hertz;
    s.law.youngs_modulus = 1e6;
    s.law.friction = 0.5;
    s.law.restitution = 0.3;
    s.md.timestep = 2e-4;
    s.duration = 200 * s.md.timestep;
    s.output_interval = 40 * s.md.timestep;
    s.box.defined = true;
    s.box.lower = Vec<3>(0.0, 0.0, -1.0);
    s.box.upper = Vec<3>(side * spacing, side * spacing, side * spacing + 1.0);
    s.box.periodic = {true, true, false};
    Wall<3> floor;
    floor.point = Vec<3>::Zero();
    floor.normal = Vec<3>::UnitZ();
    Wall<3> lid;
    lid.point = Vec<3>(0.0, 0.0, side * spacing);
    lid.normal = -Vec<3>::UnitZ();
    lid.velocity = Vec<3>(0.5, 0.0, -0.5);
    s.walls = {floor, lid};
    std::mt19937_64 rng(4);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    for (int k = 0; k < side; ++k) {
        for (int j = 0; j < side; ++j) {
            for (int i = 0; i < side; ++i) {
                const Vec<3> x = (Vec<3>(i, j, k) + Vec<3>::Constant(0.5)) * spacing;
                const double d = 1.0 + 0.2 * u(rng);
                const bool fixed = k == 0;
                const Vec<3> v =
                    fixed ? Vec<3>::Zero() : Vec<3>(3.0 * u(rng), 3.0 * u(rng), 3.0 * u(rng));
                const Vec<3> w = fixed ? Vec<3>::Zero() : Vec<3>(u(rng), u(rng), u(rng));
                add_grain<3>(s, x, v, d, 1.0, w, identity_orientation<3>(), fixed);
            }
        }
    }
    s.initial.wall_point = {floor.point, lid.point};
    validate(s);
    return s;
}

// The states at the output instants and the series rows of an md run.
template <int D>
struct Record {
    std::vector<State<D>> states;
    std::vector<std::vector<double>> series;
    std::uint64_t rebuilds = 0;
};

template <int D>
Record<D> record_run(const Scene<D>& scene, int threads) {
    const ThreadCount scope(threads);
    MolecularDynamics<D> md(scene);
    State<D> s = scene.initial;
    md.start(s);
    Record<D> r;
    std::vector<double> row(md.series_names().size());
    for (double t = scene.output_interval; t <= scene.duration * (1 + 1e-12);
         t += scene.output_interval) {
        md.advance(s, t);
        md.series_values(row);
        r.states.push_back(s);
        r.series.push_back(row);
    }
    r.rebuilds = md.rebuilds();
    return r;
}

template <int D>
void check_threads(const Scene<D>& scene) {
    REQUIRE(scene.grain_count() > 2048);
    const Record<D> one = record_run(scene, 1);
    const Record<D> two = record_run(scene, 2);
    REQUIRE(one.states.size() == 5);
    REQUIRE(two.states.size() == one.states.size());
    for (std::size_t k = 0; k < one.states.size(); ++k) {
        INFO("output " << k << " at t = " << one.states[k].time);
        CHECK(same_state(one.states[k], two.states[k]));
        CHECK(same_bits(one.series[k], two.series[k]));
    }
    // The run exercised what it should: lasting and sliding contacts, neighbour rebuilds.
    const MolecularDynamics<D> probe(scene);
    const std::vector<std::string> names = probe.series_names();
    const std::vector<double>& last = one.series.back();
    auto value = [&](const std::string& name) {
        return last[std::find(names.begin(), names.end(), name) - names.begin()];
    };
    CHECK(value("contacts") > 100);
    CHECK(value("sliding_contacts") > 10);
    CHECK(one.rebuilds > 1);
}

} // namespace

TEST_CASE("md determinism: 1 and 2 threads give the same bits (2D, linear, cohesion)",
          "[solvers][md][validation]") {
    check_threads(load<2>("determinism/mixed_2d.toml"));
}

TEST_CASE("md determinism: 1 and 2 threads give the same bits (3D, Hertz-Mindlin)",
          "[solvers][md][validation]") {
    check_threads(mixed_3d_scene());
}

TEST_CASE("md determinism: grains run --threads 1 and 2 write the same datasets",
          "[solvers][md][validation]") {
    const std::filesystem::path scene = case_file("determinism/mixed_2d.toml");
    const std::filesystem::path one = scratch_path("threads_1.h5");
    const std::filesystem::path two = scratch_path("threads_2.h5");
    for (const auto& [threads, out] : {std::pair{1, one}, std::pair{2, two}}) {
        const CliOutcome o = run_cli("--threads " + std::to_string(threads) + " run " +
                                     scene.string() + " --method md --quiet --out " + out.string());
        INFO(o.err);
        REQUIRE(o.code == 0);
    }
    const RunReader a(one), b(two);
    CHECK(a.status() == "completed");
    CHECK(b.status() == "completed");
    REQUIRE(a.frame_count() == 6);
    REQUIRE(b.frame_count() == a.frame_count());
    for (std::size_t k = 0; k < a.frame_count(); ++k) {
        INFO("frame " << k);
        CHECK(same_state(a.read_state<2>(k), b.read_state<2>(k)));
        const FrameContacts<2> ca = a.read_contacts<2>(k), cb = b.read_contacts<2>(k);
        CHECK(same_bits(ca.i, cb.i));
        CHECK(same_bits(ca.j, cb.j));
        CHECK(same_bits(ca.shift, cb.shift));
        CHECK(same_bits(ca.normal, cb.normal));
        CHECK(same_bits(ca.force, cb.force));
        CHECK(same_bits(ca.gap, cb.gap));
        CHECK(same_bits(ca.status, cb.status));
    }
    CHECK(a.read_contacts<2>(a.frame_count() - 1).size() > 100);
    REQUIRE(a.series_names() == b.series_names());
    CHECK(same_bits(a.read_series("time"), b.read_series("time")));
    for (const std::string& name : a.series_names()) {
        INFO("series " << name);
        CHECK(same_bits(a.read_series(name), b.read_series(name)));
    }
    for (const std::filesystem::path& p : {one, two}) {
        std::filesystem::remove(p);
        std::filesystem::remove(std::filesystem::path(p).replace_extension(".xdmf"));
    }
}

// The moving boundaries above the parallel threshold: the drives' loads, the cell's stress
// and the Lees–Edwards images are sums over contacts, and must not depend on the thread count.
TEST_CASE("md determinism: 1 and 2 threads give the same bits with rough-wall bodies and with a "
          "stress-controlled Lees-Edwards cell",
          "[solvers][md][validation][boundaries]") {
    const std::filesystem::path root(GRAINS_SOURCE_DIR);
    // The generated plane shear, 2600 disks between a fixed rough wall and a servo-loaded one
    // dragged along x, given a temperature so that they collide with each other and the walls
    // at once.
    const std::vector<std::string> walls = {
        "duration=0.2",          "output_interval=0.04",           "box.upper=[120.0, 42.0]",
        "generate.2.count=2600", "generate.2.upper=[120.0, 41.0]", "generate.2.temperature=50.0"};
    const Scene<2> bodies = std::get<Scene<2>>(
        read_scene_file(root / "problems/scenes/plane_shear_generated_2d.toml", walls));
    REQUIRE(bodies.rigid_body_count() == 2);
    check_threads(bodies);
    // The wall-free plane shear, about 2600 disks (a hot gas, to collide at once), its height
    // following σ_yy = 1.
    const std::vector<std::string> cell = {"duration=0.2", "output_interval=0.04",
                                           "cell.upper=[60.0, 70.0]",
                                           "generate.0.temperature=50.0"};
    const Scene<2> sheared =
        std::get<Scene<2>>(read_scene_file(root / "problems/shear/le_shear_2d.toml", cell));
    REQUIRE(sheared.cell.any_stress_axis());
    check_threads(sheared);
}
