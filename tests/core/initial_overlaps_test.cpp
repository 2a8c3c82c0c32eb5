#include "core/initial_overlaps.hpp"

#include "core/scene_reader.hpp"

#include <catch2/catch.hpp>

using namespace grains;

namespace {

Scene<2> scene_of(const std::string& grains_and_walls) {
    const AnyScene any = read_scene_text("dimension = 2\nduration = 1\n[box]\nlower = [0, -5]\n"
                                         "upper = [10, 5]\nperiodic = [true, false]\n" +
                                             grains_and_walls,
                                         "o.toml");
    return std::get<Scene<2>>(any);
}

std::string grain(double x, double y, double d) {
    return "[[grain]]\nposition = [" + std::to_string(x) + ", " + std::to_string(y) +
           "]\ndiameter = " + std::to_string(d) + "\ndensity = 1\n";
}

} // namespace

TEST_CASE("grains exactly in contact do not overlap, interpenetrating ones do",
          "[core][initial_overlaps]") {
    // A row of touching unit disks along the periodic axis, spacing exactly 1: no overlap,
    // including the pair across the periodic boundary (x = 9.5 and 0.5 + 10).
    std::string row;
    for (int k = 0; k < 10; ++k) {
        row += grain(0.5 + k, 0.0, 1.0);
    }
    CHECK(find_initial_overlaps(scene_of(row)).count == 0);

    // Shift one grain by 0.1 towards its neighbour: one overlap of 0.1.
    std::string shifted = row;
    shifted.replace(shifted.find("[3.500000, 0.000000]"), 20, "[3.400000, 0.000000]");
    const InitialOverlaps o = find_initial_overlaps(scene_of(shifted));
    REQUIRE(o.count == 1);
    CHECK(o.first[0].i == 2);
    CHECK(o.first[0].j == 3);
    CHECK(o.first[0].overlap == Approx(0.1).epsilon(1e-12));
}

TEST_CASE("overlaps across the periodic boundary and with walls are found",
          "[core][initial_overlaps]") {
    const std::string walls = "[[wall]]\npoint = [0, -1]\nnormal = [0, 1]\n";
    const Scene<2> s =
        scene_of(grain(0.2, 0.0, 1.0) + grain(9.6, 0.0, 1.0) + grain(5.0, -0.8, 1.0) + walls);
    const InitialOverlaps o = find_initial_overlaps(s);
    REQUIRE(o.count == 2);
    // Grains 0 and 1 through the boundary: distance 0.6, overlap 0.4.
    CHECK(o.first[0].i == 0);
    CHECK(o.first[0].j == 1);
    CHECK(o.first[0].overlap == Approx(0.4).epsilon(1e-12));
    // Grain 2 on the wall (body n + 0 = 3): centre 0.2 above it, overlap 0.3.
    CHECK(o.first[1].i == 2);
    CHECK(o.first[1].j == 3);
    CHECK(o.first[1].overlap == Approx(0.3).epsilon(1e-12));
    CHECK(describe_overlaps(s, o) ==
          "2 overlaps at t = 0: grain 0 and grain 1 by 0.4, grain 2 and wall 0 by 0.3");
}

TEST_CASE("only the first pairs are reported, all are counted", "[core][initial_overlaps]") {
    std::string pile;
    for (int k = 0; k < 12; ++k) {
        pile += grain(0.5 + 0.5 * k, 0.0, 1.0); // every neighbour overlaps by 0.5
    }
    const Scene<2> s = scene_of(pile);
    const InitialOverlaps o = find_initial_overlaps(s, 3);
    CHECK(o.first.size() == 3);
    CHECK(o.count == 11); // nearest neighbours only: next-nearest ones exactly touch
    CHECK(describe_overlaps(s, o).find(", …") != std::string::npos);
}
