// The limits of docs/scene-file.md "Input limits", and the checks the reader makes so that a
// scene `grains check` accepts can run: each case was found by fuzzing or a fresh machine.
#include "core/errors.hpp"
#include "core/scene_limits.hpp"
#include "core/scene_reader.hpp"

#include <catch2/catch.hpp>

#include <cmath>
#include <string>
#include <vector>

using namespace grains;

namespace {

// Two disks in a periodic box of length 4 along x.
const std::string limits_scene = R"(dimension = 2
duration = 0.05
output_interval = 1e-3

[law]
kn = 1e5

[[grain]]
position = [0.0, 0.0]
diameter = 1.0
density = 1.0

[[grain]]
position = [1.5, 0.0]
diameter = 1.0
density = 1.0

[box]
lower = [-2.0, -5.0]
upper = [2.0, 5.0]
periodic = [true, false]
)";

std::string limits_error(const std::string& text, std::vector<std::string> overrides = {}) {
    try {
        read_scene_text(text, "scene.toml", overrides);
    } catch (const SceneError& e) {
        return e.what();
    }
    return "(no error)";
}

std::string repeated(const std::string& part, int n, const std::string& separator) {
    std::string s;
    for (int k = 0; k < n; ++k) {
        s += (k ? separator : "") + part;
    }
    return s;
}

const std::string too_deep = "nesting deeper than 64 levels";

} // namespace

TEST_CASE("nesting beyond 64 levels is refused before parsing, with its position",
          "[core][scene_limits]") {
    const std::string head = "dimension = 2\nduration = 1\n";
    SECTION("a dotted key of 30 000 parts") {
        const std::string e = limits_error(head + repeated("a", 30000, ".") + " = 1\n");
        // The 64th dot makes the 65th part: column 2 × 64 = 128.
        CHECK(e.rfind("scene.toml:3:128: " + too_deep, 0) == 0);
    }
    SECTION("a table header 10⁵ parts deep (toml++ overflowed its stack on it)") {
        const std::string e = limits_error(head + "[" + repeated("a", 100000, ".") + "]\n");
        CHECK(e.rfind("scene.toml:3:129: " + too_deep, 0) == 0);
    }
    SECTION("arrays and inline tables within each other") {
        CHECK(limits_error(head + "x = " + std::string(100, '[') + std::string(100, ']'))
                  .rfind("scene.toml:3:69: " + too_deep, 0) == 0);
        CHECK(limits_error(head + "x = " + repeated("{a = ", 80, "") + "1" + std::string(80, '}'))
                  .find(too_deep) != std::string::npos);
    }
    SECTION("a header's depth adds to its keys'") {
        const std::string e = limits_error(head + "[" + repeated("a", 40, ".") + "]\n" +
                                           repeated("b", 40, ".") + " = 1\n");
        CHECK(e.rfind("scene.toml:4:", 0) == 0);
        CHECK(e.find(too_deep) != std::string::npos);
    }
    SECTION("dots and brackets in strings and comments do not count") {
        const std::string deep = repeated("a", 100, ".") + std::string(100, '[');
        const std::string text = head + "description = \"" + deep + "\" # " + deep + "\n" +
                                 "[law] # " + deep + "\nkn = 1.5\n" + "\"" + deep +
                                 "\" = 1\n"
                                 "'''x''' = '''" +
                                 deep + "\n" + deep + "'''\n";
        const std::string e = limits_error(text);
        CHECK(e.find(too_deep) == std::string::npos);
        CHECK(e.rfind("scene.toml:", 0) == 0); // the parser's own verdict on the quoted keys
    }
    SECTION("nesting within the limit parses") {
        CHECK_NOTHROW(check_nesting(head + "[" + repeated("a", 60, ".") + "]\nb.c.d = [[1.5]]\n",
                                    "scene.toml"));
        CHECK_NOTHROW(check_nesting("x = [{a.b = [1.5, 2.5]}, {c = {d = 1}}]\n", "scene.toml"));
    }
    SECTION("an override of more than 64 parts") {
        CHECK(limits_error(limits_scene, {repeated("a", 30000, ".") + "=1"})
                  .find(": the key has 30000 parts: at most 64 are allowed") != std::string::npos);
    }
}

TEST_CASE("an output interval giving more than 10⁷ frames is refused", "[core][scene_limits]") {
    CHECK(limits_error(limits_scene, {"output_interval=5e-324"}) ==
          "--set output_interval=5e-324: output_interval = 5e-324: gives inf output frames over "
          "duration 0.05: at most 10000000 are allowed (docs/scene-file.md, \"Input limits\")");
    CHECK(limits_error(limits_scene, {"output_interval=1e-9"}).find("gives 5e+07 output frames") !=
          std::string::npos);
    // 5 · 10⁶ + 1 frames are within the limit.
    CHECK(limits_error(limits_scene, {"output_interval=1e-8"}) == "(no error)");
}

TEST_CASE("a grain whose mass or moment of inertia is 0 or ∞ is refused at its key",
          "[core][scene_limits]") {
    CHECK(limits_error(limits_scene, {"grain.0.diameter=1e-308"}) ==
          "--set grain.0.diameter=1e-308: [[grain]] 0 diameter = 1e-308: with density 1 gives a "
          "mass of 0 and a moment of inertia of 0: both must be finite and > 0");
    // The inertia m d²/8 underflows before the mass does.
    CHECK(limits_error(limits_scene, {"grain.1.diameter=1e-110"})
              .find("[[grain]] 1 diameter = 1e-110: with density 1 gives a mass of") !=
          std::string::npos);
    CHECK(limits_error(limits_scene, {"grain.1.density=1e-323"})
              .rfind("--set grain.1.density=1e-323: [[grain]] 1 density = 1e-323: with diameter 1",
                     0) == 0);
    CHECK(limits_error(limits_scene, {"grain.0.density=1e307", "grain.0.diameter=100"})
              .find("diameter = 100: with density 1e+307 gives a mass of inf") !=
          std::string::npos);
}

TEST_CASE("check refuses what run used to refuse mid-run without a position",
          "[core][scene_limits]") {
    SECTION("a cd time step written as 0 (absent, cd alone cannot run)") {
        CHECK(limits_error(limits_scene + "[cd]\ntimestep = 0\n") ==
              "scene.toml:23:12: [cd] timestep = 0: must be > 0");
        CHECK(limits_error(limits_scene + "[cd]\nsolver = \"apgd\"\n") == "(no error)");
    }
    SECTION("a skin that does not fit the periodic box") {
        CHECK(limits_error(limits_scene + "[md]\nskin = 1e5\n") ==
              "scene.toml:23:8: [md] skin = 1e5: must be below L/2 − d_max = 1 (periodic axis x "
              "of length 4, largest diameter 1), or a grain could meet two images of another");
        CHECK(limits_error(limits_scene + "[cd]\ntimestep = 1e-4\ndetection_distance = 1\n")
                  .rfind("scene.toml:24:22: [cd] detection_distance = 1: must be below", 0) == 0);
        CHECK(limits_error(limits_scene + "[md]\nskin = 0.99\n") == "(no error)");
    }
    SECTION("the default skin shrinks to fit a tight periodic box") {
        const AnyScene any =
            read_scene_text(limits_scene, "scene.toml",
                            std::vector<std::string>{"box.lower=[-1.05, -5]", "box.upper=[1.05, 5]",
                                                     "grain.1.position=[0.5, 2]"});
        const Scene<2>& s = std::get<Scene<2>>(any);
        CHECK(default_skin(s) == Approx(0.025)); // half of L/2 − d_max = 0.05, below 0.1 d_mean
        CHECK(default_skin(std::get<Scene<2>>(read_scene_text(limits_scene, "s.toml"))) ==
              Approx(0.1));
    }
}

TEST_CASE("an override index beyond any array names the allowed range", "[core][scene_limits]") {
    CHECK(limits_error(limits_scene, {"grain.99999999999999999999.diameter=1"}) ==
          "--set grain.99999999999999999999.diameter=1: index 99999999999999999999 of [[grain]] "
          "is out of range: there are 2 entries (indices 0 … 1)");
    CHECK(limits_error(limits_scene, {"grain[99999999999999999999].diameter=1"})
              .find("is out of range: there are 2 entries (indices 0 … 1)") != std::string::npos);
}

TEST_CASE("a quaternion whose squares overflow or underflow is still a rotation",
          "[core][scene_limits]") {
    const std::string sphere = R"(dimension = 3
duration = 1
[[grain]]
position = [0, 0, 0]
diameter = 1
density = 1
)";
    for (const char* q : {"[1e308, 1e308, 0, 0]", "[1e-320, 1e-320, 0, 0]"}) {
        const AnyScene any = read_scene_text(
            sphere, "s.toml", std::vector<std::string>{"grain.0.orientation=" + std::string(q)});
        const Eigen::Quaterniond o = std::get<Scene<3>>(any).initial.orientation[0];
        INFO(q);
        CHECK(o.w() == Approx(std::sqrt(0.5)));
        CHECK(o.x() == Approx(std::sqrt(0.5)));
        CHECK(o.norm() == Approx(1.0));
    }
    CHECK(limits_error(sphere, {"grain.0.orientation=[0, 0, 0, 0]"})
              .find("a quaternion [w, x, y, z] must be nonzero") != std::string::npos);
}
