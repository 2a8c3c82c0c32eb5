// The contact-geometry formulas and the stage that applies them to a Verlet list
// (core/contact_geometry.hpp, core/contact_geometry_stage.hpp): against hand-computed values,
// and against a brute-force sheared minimum image in a Lees–Edwards cell.
#include "core/boundary_motion.hpp"
#include "core/contact_geometry_stage.hpp"
#include "core/scene_reader.hpp"

#include <catch2/catch.hpp>

#include <cmath>
#include <limits>
#include <string>

using namespace grains;

TEST_CASE("contact geometry: normal, gap, branch and surface velocity by hand",
          "[core][contact_geometry]") {
    // A 3-4-5 branch between grains of radii 1.5 and 2.5: n = (0.6, 0.8), g = 5 − 4 = 1.
    const ContactGeometry<2> pair = grain_pair_geometry<2>(Vec<2>(3.0, 4.0), 4.0);
    CHECK(pair.normal == Vec<2>(0.6, 0.8));
    CHECK(pair.gap == 1.0);
    CHECK(branch_vector<2>(pair.normal, pair.gap, 1.5, 2.5) == Vec<2>(3.0, 4.0));
    // A grain of radius 0.5 with its centre 0.25 above a floor through (0, −1) of outward
    // normal +y: overlap 0.25, normal towards the wall, arm (r + g) n = 0.25 down.
    const ContactGeometry<3> wall = grain_wall_geometry<3>(Vec<3>(2.0, -0.75, 1.0), 0.5,
                                                           Vec<3>(0.0, -1.0, 0.0), Vec<3>::UnitY());
    CHECK(wall.normal == -Vec<3>::UnitY());
    CHECK(wall.gap == -0.25);
    CHECK(branch_vector<3>(wall.normal, wall.gap, 0.5, 0.0) == Vec<3>(0.0, -0.25, 0.0));
    // A disk spinning at ω = 2 about +z: its point at 0.5 ŷ moves at ω × r = (−1, 0).
    CHECK(surface_point_velocity<2>(Vec<2>(1.0, 0.0), 2.0, Vec<2>::UnitY(), 0.5) ==
          Vec<2>(0.0, 0.0));
    // In 3D, ω = ẑ and the point at 2 x̂ moves at ω × r = 2 ŷ.
    CHECK(surface_point_velocity<3>(Vec<3>::Zero(), Vec<3>::UnitZ(), Vec<3>::UnitX(), 2.0) ==
          Vec<3>(0.0, 2.0, 0.0));
}

namespace {

// Disks near the four faces and corners of a 6 × 8 Lees–Edwards cell, so that pairs meet across
// the sheared y faces and the corners.
const char* const sheared_cell_scene = R"(dimension = 2
duration = 1.0
[cell]
lower = [0.0, 0.0]
upper = [6.0, 8.0]
shear_rate = 0.3
[[grain]]
position = [0.4, 0.3]
diameter = 1.0
density = 1.0
[[grain]]
position = [5.7, 7.8]
diameter = 0.9
density = 1.0
[[grain]]
position = [2.9, 7.6]
diameter = 1.1
density = 1.0
[[grain]]
position = [3.2, 0.45]
diameter = 1.0
density = 1.0
[[grain]]
position = [5.5, 0.2]
diameter = 0.8
density = 1.0
[[grain]]
position = [1.3, 7.9]
diameter = 1.2
density = 1.0
)";

} // namespace

TEST_CASE("contact geometry stage: every candidate's normal and gap in a sheared cell",
          "[core][contact_geometry][lees_edwards]") {
    const Scene<2> scene =
        std::get<Scene<2>>(read_scene_text(sheared_cell_scene, "sheared_cell.toml"));
    const BoundaryMotion<2> boundary(scene);
    State<2> state = scene.initial;
    boundary.start(state);
    // Shear until the offset Δ is about 1.9, then a little past a wrap (|Δ| ≤ L_x/2).
    const double skin = 1.0;
    for (const int steps : {211, 1200}) {
        for (int k = 0; k < steps; ++k) {
            boundary.advance_cell(state.cell, 0.01);
        }
        VerletList<2> list(scene, skin);
        std::vector<Vec<2>> position = state.position;
        list.rebuild(position, state);
        list.refresh(state);
        measure_contact_geometry(list, scene, state, [&](std::uint32_t i) {
            return GrainSphere<2>{position[i], 0.5 * scene.grains.diameter[i]};
        });
        INFO("Lees-Edwards offset " << state.cell.shear_offset << ", wraps "
                                    << state.cell.shear_wraps);
        const ContactNetwork<2>& network = list.network();
        REQUIRE(network.size() > 3);
        for (std::size_t c = 0; c < network.size(); ++c) {
            const std::uint32_t i = network.keys()[c].i, j = list.body[c];
            REQUIRE(j < scene.grain_count());
            // The nearest image of j over the 3 × 3 sheared images (the cell is wider than
            // 2 (r_i + r_j + skin) on both axes: one image at most is a candidate).
            double nearest = std::numeric_limits<double>::infinity();
            Vec<2> nearest_branch = Vec<2>::Zero();
            for (int sx = -1; sx <= 1; ++sx) {
                for (int sy = -1; sy <= 1; ++sy) {
                    const Vec<2> l =
                        position[j] + state.cell.offset(ImageCount<2>(sx, sy)) - position[i];
                    if (l.norm() < nearest) {
                        nearest = l.norm();
                        nearest_branch = l;
                    }
                }
            }
            const double reach = 0.5 * (scene.grains.diameter[i] + scene.grains.diameter[j]);
            CHECK(network.gap()[c] == Approx(nearest - reach).margin(1e-13));
            CHECK((network.normal()[c] - nearest_branch / nearest).norm() < 1e-14);
            CHECK(network.gap()[c] < skin);
        }
    }
}

TEST_CASE("contact geometry stage: wall gaps, and the contact stress of the touching pairs",
          "[core][contact_geometry]") {
    // Three disks of diameter 1 on a periodic x axis of length 3, resting 0.05 into a floor:
    // 0–1 touch at distance 0.9, 0–2 across the periodic face at 0.8, 1–2 are 1.3 apart (a
    // candidate within the skin, not touching).
    const char* const text = R"(dimension = 2
duration = 1.0
[box]
lower = [0.0, -1.0]
upper = [3.0, 3.0]
periodic = [true, false]
[[wall]]
point = [0.0, 0.0]
normal = [0.0, 1.0]
[[grain]]
position = [0.5, 0.45]
diameter = 1.0
density = 1.0
[[grain]]
position = [1.4, 0.45]
diameter = 1.0
density = 1.0
[[grain]]
position = [2.7, 0.45]
diameter = 1.0
density = 1.0
)";
    const Scene<2> scene = std::get<Scene<2>>(read_scene_text(text, "floor.toml"));
    const BoundaryMotion<2> boundary(scene);
    State<2> state = scene.initial;
    boundary.start(state);
    VerletList<2> list(scene, 0.45);
    std::vector<Vec<2>> position = state.position;
    list.rebuild(position, state);
    measure_contact_geometry(list, scene, state, [&](std::uint32_t i) {
        return GrainSphere<2>{position[i], 0.5};
    });
    const ContactNetwork<2>& network = list.network();
    REQUIRE(network.size() == 6); // three pairs, three floor contacts
    for (std::size_t c = 0; c < network.size(); ++c) {
        const ContactKey& key = network.keys()[c];
        INFO("contact " << key.i << "-" << key.j);
        if (network.is_wall_contact(c)) {
            CHECK(network.gap()[c] == Approx(-0.05).margin(1e-15));
            CHECK(network.normal()[c] == Vec<2>(0.0, -1.0));
        } else if (key.i == 0 && key.j == 1) {
            CHECK(network.gap()[c] == Approx(-0.1).margin(1e-15));
            CHECK(network.normal()[c] == Vec<2>(1.0, 0.0));
        } else if (key.i == 0 && key.j == 2) {
            CHECK(network.gap()[c] == Approx(-0.2).margin(1e-15));
            CHECK(network.normal()[c] == Vec<2>(-1.0, 0.0)); // the image of 2 is at x = −0.3
        } else {
            CHECK(network.gap()[c] == Approx(0.3).margin(1e-15));
            CHECK(network.normal()[c] == Vec<2>(1.0, 0.0));
        }
    }
    // A unit repulsion on the touching pairs: Σ f_x ℓ_x = 0.9 + 0.8 (f and ℓ both along n), and
    // the wall contacts (no branch across the cell) are left out.
    const Vec<2> sum = contact_stress_diagonal(list, scene, [&](std::size_t c, Vec<2>& f) {
        f = network.normal()[c];
        return network.gap()[c] < 0.0;
    });
    CHECK(sum[0] == Approx(1.7).margin(1e-14));
    CHECK(sum[1] == 0.0);
}
