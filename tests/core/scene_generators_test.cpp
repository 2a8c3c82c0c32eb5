// The [[generate]] tables of the scene file (core/scene_generators.hpp): determinism from the
// seed, no overlap (against brute force over all pairs, periodic images and walls), the
// diameter laws, the solid fraction reached, lattice sites, rough walls as bodies, and the
// errors of bad inputs.
#include "core/errors.hpp"
#include "core/initial_overlaps.hpp"
#include "core/scene_generators.hpp"
#include "core/scene_reader.hpp"

#include <catch2/catch.hpp>

#include <cmath>
#include <filesystem>
#include <iomanip>
#include <random>
#include <sstream>
#include <string>

using namespace grains;

namespace {

template <int D>
Scene<D> generated_scene(const std::string& text) {
    return std::get<Scene<D>>(read_scene_text(text, "scene.toml"));
}

std::string generator_error(const std::string& text) {
    try {
        read_scene_text(text, "scene.toml");
    } catch (const SceneError& e) {
        return e.what();
    }
    return "(no error)";
}

// A 2D channel periodic along x between two flat walls, with one explicit grain.
std::string channel_2d(const std::string& generate, int seed = 7) {
    return "dimension = 2\nduration = 1.0\nseed = " + std::to_string(seed) + R"(
[box]
lower = [0.0, 0.0]
upper = [20.0, 16.0]
periodic = [true, false]
[[wall]]
point = [0.0, 0.0]
normal = [0.0, 1.0]
[[wall]]
point = [0.0, 16.0]
normal = [0.0, -1.0]
[[grain]]
position = [19.8, 8.0]
diameter = 2.0
density = 1.0
)" + generate;
}

// A scene in the box [0, upper] with these periodic axes, then `rest`.
std::string boxed_scene(int dimension, const std::string& upper, const std::string& periodic,
                        const std::string& rest) {
    return "dimension = " + std::to_string(dimension) + "\nduration = 1.0\n[box]\nlower = " +
           (dimension == 2 ? "[0.0, 0.0]" : "[0.0, 0.0, 0.0]") + "\nupper = " + upper +
           "\nperiodic = " + periodic + "\n" + rest;
}

const std::string gas_120 = R"(
[[generate]]
kind = "random"
count = 120
diameter = 1.0
density = 1.0
)";

// Largest interpenetration over all pairs (nearest periodic image) and grain–wall pairs.
template <int D>
double worst_overlap(const Scene<D>& s) {
    double worst = -1e300;
    const auto& x = s.initial.position;
    const auto& d = s.grains.diameter;
    for (std::size_t i = 0; i < s.grain_count(); ++i) {
        for (std::size_t j = i + 1; j < s.grain_count(); ++j) {
            Vec<D> dx = x[j] - x[i];
            for (int a = 0; a < D; ++a) {
                const double L = s.box.upper[a] - s.box.lower[a];
                if (s.box.periodic[a]) {
                    dx[a] -= L * std::round(dx[a] / L);
                }
            }
            worst = std::max(worst, 0.5 * (d[i] + d[j]) - dx.norm());
        }
        for (const Wall<D>& w : s.walls) {
            worst = std::max(worst, 0.5 * d[i] - (x[i] - w.point).dot(w.normal));
        }
    }
    return worst;
}

} // namespace

TEST_CASE("generators: the same seed gives the same grains, another seed others",
          "[core][generators]") {
    const std::string lattice = R"(
[[generate]]
kind = "lattice"
lattice = "square"
diameter = 0.8
spacing = 1.0
perturbation = 0.05
density = 1.0
lower = [0.0, 1.0]
upper = [20.0, 4.0]
)";
    const Scene<2> a = generated_scene<2>(channel_2d(lattice + gas_120));
    const Scene<2> b = generated_scene<2>(channel_2d(lattice + gas_120));
    const Scene<2> c = generated_scene<2>(channel_2d(lattice + gas_120, 8));
    REQUIRE(a.grain_count() == b.grain_count());
    REQUIRE(a.grain_count() == c.grain_count()); // counts do not depend on the seed here
    std::size_t same_as_other_seed = 0;
    for (std::size_t i = 0; i < a.grain_count(); ++i) {
        CHECK(a.initial.position[i] == b.initial.position[i]);
        CHECK(a.grains.diameter[i] == b.grains.diameter[i]);
        same_as_other_seed += a.initial.position[i] == c.initial.position[i];
    }
    // Only the explicit grain is where it was.
    CHECK(same_as_other_seed == 1);
}

TEST_CASE("generators: the random stream is the documented one", "[core][generators]") {
    // std::mt19937_64's 10000th output is fixed by the C++ standard ([rand.predef]); the
    // scene's stream seeds it with splitmix64(splitmix64(seed) xor k) and keeps 53 bits a draw
    // (docs/scene-file.md): these are its first two draws for seed 1, generator 0, on every
    // machine.
    std::mt19937_64 standard;
    standard.discard(9999);
    CHECK(standard() == 9981545732273789042ULL);
    SceneRandom random(1, 0);
    CHECK(random.uniform() == 0x1.c41664bccfccap-2);
    CHECK(random.uniform() == 0x1.5048b06e200cap-2);
}

TEST_CASE("generators: a random assembly overlaps nothing, across periodic images and walls",
          "[core][generators]") {
    const Scene<2> s = generated_scene<2>(channel_2d(R"(
[[generate]]
kind = "random"
solid_fraction = 0.45
diameter = 0.8
spread = 0.3
density = 1.0
)"));
    REQUIRE(s.grain_count() > 250);
    CHECK(worst_overlap(s) <= 0.0);
    CHECK(find_initial_overlaps(s, 1, 0.0).count == 0);
    // Grains reach across the seam x = 0 ≡ 20: the periodic axis is filled, not walled off.
    bool near_seam = false;
    for (std::size_t i = 1; i < s.grain_count(); ++i) {
        near_seam = near_seam || s.initial.position[i][0] < 0.3 || s.initial.position[i][0] > 19.7;
    }
    CHECK(near_seam);

    const Scene<3> cube =
        generated_scene<3>(boxed_scene(3, "[6.0, 6.0, 6.0]", "[true, true, true]", R"([[generate]]
kind = "random"
count = 150
diameters = [0.8, 1.2]
fractions = [1.0, 1.0]
density = 2.0
)"));
    REQUIRE(cube.grain_count() == 150);
    CHECK(worst_overlap(cube) <= 0.0);
}

TEST_CASE("generators: random sequential addition comes close to its saturation",
          "[core][generators]") {
    // Equal disks jam at Φ ≈ 0.547 (Feder 1980; Hinrichsen, Feder & Jøssang 1986): 0.535 is
    // within the last 2 % of it, where plain uniform tries would take ~10⁵ each.
    const Scene<2> s =
        generated_scene<2>(boxed_scene(2, "[20.0, 20.0]", "[true, true]", R"([[generate]]
kind = "random"
solid_fraction = 0.535
diameter = 1.0
spread = 0.0
density = 1.0
)"));
    CHECK(s.grain_count() == 272);
    CHECK(worst_overlap(s) <= 0.0);
}

TEST_CASE("generators: diameters follow their law", "[core][generators]") {
    // 400 draws uniform in [0.4, 0.6]: standard deviation 0.2/√12 = 0.058, so the mean is
    // within 4 standard errors 4 · 0.058/√400 = 0.0115 of d (a failure rate of 6e-5 over seeds).
    const Scene<2> s = generated_scene<2>(channel_2d(R"(
[[generate]]
kind = "random"
count = 400
diameter = 0.5
spread = 0.2
density = 1.0
)"));
    REQUIRE(s.grain_count() == 401);
    double sum = 0.0;
    for (std::size_t i = 1; i < s.grain_count(); ++i) {
        const double d = s.grains.diameter[i];
        CHECK(d >= 0.4);
        CHECK(d <= 0.6);
        sum += d;
    }
    CHECK(std::abs(sum / 400 - 0.5) < 0.0115);

    // A list with number fractions 3 : 1: the share of d = 0.5 is 0.25 ± 4 √(0.25·0.75/400).
    const Scene<2> two = generated_scene<2>(channel_2d(R"(
[[generate]]
kind = "random"
count = 400
diameters = [0.3, 0.5]
fractions = [3, 1]
density = 1.0
)"));
    std::size_t large = 0;
    for (std::size_t i = 1; i < two.grain_count(); ++i) {
        const double d = two.grains.diameter[i];
        CHECK((d == 0.3 || d == 0.5));
        large += d == 0.5;
    }
    CHECK(std::abs(large / 400.0 - 0.25) < 4 * std::sqrt(0.25 * 0.75 / 400));
}

TEST_CASE("generators: a solid fraction is reached to one grain", "[core][generators]") {
    const Scene<2> s = generated_scene<2>(channel_2d(R"(
[[generate]]
kind = "random"
solid_fraction = 0.4
diameter = 1.0
density = 1.0
lower = [0.0, 2.0]
upper = [20.0, 12.0]
temperature = 0.5
)"));
    const double volume = 20.0 * 10.0;
    double solid = 0.0;
    Vec<2> momentum = Vec<2>::Zero();
    double twice_energy = 0.0;
    for (std::size_t i = 1; i < s.grain_count(); ++i) {
        solid += grain_volume<2>(s.grains.diameter[i]);
        CHECK(s.initial.position[i][1] >= 2.0 + 0.5 * s.grains.diameter[i]);
        CHECK(s.initial.position[i][1] <= 12.0 - 0.5 * s.grains.diameter[i]);
        momentum += s.grains.mass[i] * s.initial.velocity[i];
        twice_energy += s.grains.mass[i] * s.initial.velocity[i].squaredNorm();
    }
    const std::size_t n = s.grain_count() - 1;
    REQUIRE(s.generated.size() == 1);
    CHECK(s.generated[0].count == n);
    CHECK(s.generated[0].first == 1);
    CHECK(s.generated[0].solid_fraction == Approx(solid / volume).epsilon(1e-12));
    // The rule adds grains while Σ v + v_next/2 ≤ Φ V: within half the largest grain.
    CHECK(std::abs(solid - 0.4 * volume) <= 0.5 * grain_volume<2>(1.2));
    // The gas: zero momentum and T = Σ m |v|² / (D n) = 0.5, to round-off.
    CHECK(momentum.norm() < 1e-12 * std::sqrt(twice_energy * n));
    CHECK(twice_energy / (2.0 * n) == Approx(0.5).epsilon(1e-12));
}

TEST_CASE("generators: lattice sites", "[core][generators]") {
    const Scene<2> square = generated_scene<2>(R"(dimension = 2
duration = 1.0
[[generate]]
kind = "lattice"
lattice = "square"
counts = [3, 2]
origin = [1.0, -2.0]
spacing = 1.5
diameter = 1.0
density = 1.0
)");
    REQUIRE(square.grain_count() == 6);
    for (std::size_t k = 0; k < 6; ++k) {
        CHECK(square.initial.position[k] ==
              Vec<2>(1.0 + 1.5 * double(k % 3), -2.0 + 1.5 * double(k / 3)));
    }

    // Hexagonal filling a periodic box of 4 × 2 rows exactly: 8 sites per row pair, every grain
    // touching its 6 neighbours, no overlap across the seams.
    const double h = std::sqrt(3.0) / 2.0;
    std::ostringstream height;
    height << std::setprecision(17) << 4 * h;
    const Scene<2> hex = generated_scene<2>("dimension = 2\nduration = 1.0\n[box]\nlower = [0.0, "
                                            "0.0]\nupper = [4.0, " +
                                            height.str() + R"(]
periodic = [true, true]
[[generate]]
kind = "lattice"
lattice = "hexagonal"
diameter = 1.0
density = 1.0
)");
    REQUIRE(hex.grain_count() == 16);
    CHECK(find_initial_overlaps(hex).count == 0);
    CHECK(find_initial_overlaps(hex, 1, -1e-9).count == 16 * 6 / 2);
    CHECK(hex.initial.position[0] == Vec<2>(0.25, 0.5 * h));
    CHECK(hex.initial.position[1] == Vec<2>(1.25, 0.5 * h));
    CHECK(hex.generated[0].solid_fraction == Approx(16 * grain_volume<2>(1.0) / (16 * h)));

    const Scene<3> cubic = generated_scene<3>(R"(dimension = 3
duration = 1.0
[[generate]]
kind = "lattice"
lattice = "cubic"
counts = [2, 3, 4]
origin = [0.5, 0.5, 0.5]
diameter = 1.0
density = 1.0
)");
    REQUIRE(cubic.grain_count() == 24);
    CHECK(cubic.initial.position[23] == Vec<3>(1.5, 2.5, 3.5));
    CHECK(cubic.initial.position[5] == Vec<3>(1.5, 2.5, 0.5));

    // fcc: 2 × 2 × 2 conventional cells of side a√2, 4 sites each.
    const Scene<3> fcc = generated_scene<3>(R"(dimension = 3
duration = 1.0
[[generate]]
kind = "lattice"
lattice = "fcc"
counts = [2, 2, 2]
origin = [0.0, 0.0, 0.0]
diameter = 1.0
density = 1.0
)");
    REQUIRE(fcc.grain_count() == 32);
    const double c = 1.0 / std::sqrt(2.0); // half the cell side
    for (std::size_t k = 0; k < fcc.grain_count(); ++k) {
        const Vec<3> i = fcc.initial.position[k] / c;
        const Vec<3> whole = i.array().round().matrix();
        CHECK((i - whole).norm() < 1e-12);
        CHECK(std::fmod(whole.sum(), 2.0) == 0.0);
    }
    CHECK(find_initial_overlaps(fcc).count == 0);
}

TEST_CASE("generators: a rough wall is a body of glued grains with its drive",
          "[core][generators]") {
    const Scene<2> s =
        generated_scene<2>(boxed_scene(2, "[10.0, 10.0]", "[true, false]", R"([[body]]
[[grain]]
position = [5.0, 5.0]
diameter = 1.0
density = 1.0
body = 0
[[generate]]
kind = "rough_wall"
height = 9.0
diameter = 1.0
spread = 0.1
spacing = 1.1
density = 2.0
control = ["velocity", "force"]
velocity = [0.5, 0.0]
force = [0.0, -10.0]
servo_gain = 3.0
)"));
    // round(10 / 1.1) = 9 grains, 10/9 apart.
    REQUIRE(s.grain_count() == 10);
    REQUIRE(s.rigid_body_count() == 2);
    for (std::size_t i = 1; i < 10; ++i) {
        CHECK(s.grains.body[i] == 1);
        CHECK(s.initial.position[i] == Vec<2>((double(i - 1) + 0.5) * (10.0 / 9.0), 9.0));
        CHECK(s.grains.diameter[i] >= 0.9);
        CHECK(s.grains.diameter[i] <= 1.1);
    }
    const Body<2>& wall = s.bodies[1];
    CHECK(wall.control[0] == AxisControl::velocity);
    CHECK(wall.control[1] == AxisControl::force);
    CHECK(wall.velocity.constant == Vec<2>(0.5, 0.0));
    CHECK(wall.force == Vec<2>(0.0, -10.0));
    CHECK(wall.servo_gain == 3.0);
    CHECK(s.generated[0].body == 1);

    const Scene<3> layer =
        generated_scene<3>(boxed_scene(3, "[5.0, 8.0, 4.0]", "[true, false, true]", R"([[generate]]
kind = "rough_wall"
height = 0.5
diameter = 1.0
density = 1.0
)"));
    CHECK(layer.grain_count() == 20);
    CHECK(layer.bodies.size() == 1);
    CHECK(find_initial_overlaps(layer, 1, 0.0).count == 0);
}

TEST_CASE("generators: the example plane-shear scene", "[core][generators]") {
    const auto any = read_scene_file(std::filesystem::path(GRAINS_SOURCE_DIR) /
                                     "problems/scenes/plane_shear_generated_2d.toml");
    const Scene<2>& s = std::get<Scene<2>>(any);
    REQUIRE(s.generated.size() == 3);
    CHECK(s.generated[0].count == 40);
    CHECK(s.generated[1].count == 40);
    CHECK(s.generated[2].count == 1000);
    CHECK(s.grain_count() == 1080);
    CHECK(s.rigid_body_count() == 2);
    // 1000 E[πd²/4] / 1600 with E[d²] = 1 + 0.2²/3: 0.497, within 4 standard errors of the
    // mean of 1000 draws of d² (standard deviation ≈ 2 · 0.2/√3 = 0.23): 4 · 0.785 · 0.0073 / 1.6.
    CHECK(std::abs(s.generated[2].solid_fraction - 0.497) < 0.015);
    CHECK(find_initial_overlaps(s).count == 0);
}

TEST_CASE("generators: bad inputs name their key", "[core][generators]") {
    const auto error_with = [](const std::string& keys) {
        return generator_error(channel_2d("[[generate]]\n" + keys));
    };
    const std::string random = "kind = \"random\"\ndiameter = 1.0\ndensity = 1.0\n";
    std::string m = error_with(random + "solid_fraction = 0.7\nmax_attempts = 200\n"
                                        "lower = [0.0, 1.0]\nupper = [20.0, 6.0]\n");
    CHECK_THAT(m, Catch::Contains("[[generate]] 0 solid_fraction = 0.7"));
    CHECK_THAT(m, Catch::Contains("RSA saturates"));
    CHECK_THAT(m, Catch::Contains("[cell]"));
    CHECK_THAT(m, Catch::Contains("solid fraction 0."));

    m = error_with(random + "count = 10\nlower = [0.0, -1.0]\n");
    CHECK_THAT(m, Catch::Contains("lower = [0.0, -1.0]: the region must lie in the box"));
    m = error_with(random + "count = 10\nspread = 1.0\n");
    CHECK_THAT(m, Catch::Contains("spread = 1.0: must be in [0, 1)"));
    m = error_with(random + "count = 10\nspread = -0.1\n");
    CHECK_THAT(m, Catch::Contains("spread = -0.1: must be in [0, 1)"));
    m = error_with("kind = \"poisson\"\n");
    CHECK_THAT(m, Catch::Contains("[[generate]] 0 kind = \"poisson\""));
    m = error_with(random + "count = 1000000000000\n");
    CHECK_THAT(m, Catch::Contains("count = 1000000000000"));
    CHECK_THAT(m, Catch::Contains("at most 1e+07"));
    m = error_with(random + "count = 10\nsolid_fraction = 0.1\n");
    CHECK_THAT(m, Catch::Contains("give one of count"));
    m = error_with(random + "count = 10\ncolor = 1\n");
    CHECK_THAT(m, Catch::Contains("unknown key 'color'"));
    m = error_with("kind = \"rough_wall\"\nheight = 8.0\ndiameter = 1.0\ndensity = 1.0\n"
                   "spacing = 0.9\n");
    CHECK_THAT(m, Catch::Contains("spacing = 0.9: gives 22 grains"));
    m = error_with("kind = \"rough_wall\"\nheight = 8.0\ndiameter = 1.0\ndensity = 1.0\n");
    CHECK_THAT(m, Catch::Contains("height = 8.0: puts a grain of the wall on a grain"));
    m = error_with("kind = \"lattice\"\nlattice = \"fcc\"\ndiameter = 1.0\ndensity = 1.0\n");
    CHECK_THAT(m, Catch::Contains("lattice = \"fcc\""));
    m = error_with("kind = \"lattice\"\nlattice = \"square\"\ndiameter = 1.0\ndensity = 1.0\n"
                   "perturbation = 0.1\n");
    CHECK_THAT(m, Catch::Contains("perturbation = 0.1: must be at most"));
    m = error_with("kind = \"lattice\"\nlattice = \"square\"\ndiameter = 1.0\ndensity = 1.0\n"
                   "spacing = 0.9\n");
    CHECK_THAT(m, Catch::Contains("spacing = 0.9: must be at least the diameter"));
    m = generator_error("dimension = 2\nduration = 1.0\n[[generate]]\nkind = \"rough_wall\"\n"
                        "height = 0.0\ndiameter = 1.0\ndensity = 1.0\n");
    CHECK_THAT(m, Catch::Contains("periodic axes of a [box]"));
}
