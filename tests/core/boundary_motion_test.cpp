// The driven boundary (core/boundary.hpp, core/boundary_motion.hpp): imposed velocity programs,
// the response of a force-controlled axis, and the scene keys of bodies and load-controlled
// walls with their errors.
#include "core/boundary_motion.hpp"
#include "core/errors.hpp"
#include "core/scene_reader.hpp"

#include <catch2/catch.hpp>

#include <string>

using namespace grains;

namespace {

const std::string lid_scene = R"(dimension = 2
duration = 1.0
gravity = [0.0, -1.0]
[law]
kn = 1.0e4
[box]
lower = [0.0, 0.0]
upper = [4.0, 10.0]
periodic = [true, false]
[[wall]]
point = [0.0, 0.0]
normal = [0.0, 1.0]
[[wall]]
point = [0.0, 5.0]
normal = [0.0, -1.0]
pressure = 2.0
mass = 3.0
[[body]]
control = ["velocity", "force"]
velocity = [0.5, 0.0]
force = [0.0, -4.0]
servo_gain = 10.0
[[grain]]
position = [0.5, 0.5]
diameter = 1.0
density = 1.0
[[grain]]
position = [0.5, 3.0]
diameter = 1.0
density = 1.0
body = 0
[[grain]]
position = [1.5, 3.0]
diameter = 1.0
density = 1.0
body = 0
)";

std::string boundary_error(const std::string& from, const std::string& to) {
    std::string text = lid_scene;
    const std::size_t at = text.find(from);
    REQUIRE(at != std::string::npos);
    text.replace(at, from.size(), to);
    try {
        read_scene_text(text, "lid.toml");
    } catch (const SceneError& e) {
        return e.what();
    }
    return "(no error)";
}

} // namespace

TEST_CASE("a velocity program gives exact displacements", "[core][boundary]") {
    VelocityProgram<2> p;
    p.time = {0.0, 1.0, 3.0};
    p.value = {Vec<2>(0.0, 2.0), Vec<2>(1.0, 2.0), Vec<2>(1.0, -2.0)};
    CHECK(p.at(0.5) == Vec<2>(0.5, 2.0));
    CHECK(p.at(2.0) == Vec<2>(1.0, 0.0));
    CHECK(p.at(7.0) == Vec<2>(1.0, -2.0));
    // ∫ v: x = t²/2 on [0, 1], then 1/2 + (t − 1); y = 2 t on [0, 1], then the ramp to −2.
    CHECK(p.displacement(0.5).x() == 0.125);
    CHECK(p.displacement(2.0).x() == 1.5);
    CHECK(p.displacement(2.0).y() == 2.0 + 1.0);
    CHECK(p.displacement(3.0).y() == 2.0);
    CHECK(p.displacement(4.0) == Vec<2>(3.5, 0.0));
    VelocityProgram<2> constant;
    constant.constant = Vec<2>(3.0, -1.0);
    CHECK(constant.displacement(2.0) == Vec<2>(6.0, -2.0));
}

TEST_CASE("a force axis responds by its servo or its mass", "[core][boundary]") {
    const LoadResponse servo{-4.0, 10.0, 0.0}, mass{-4.0, 0.0, 2.0};
    CHECK(servo.respond(7.0, 1.0, 0.1) == Approx(-0.3));
    CHECK(servo.respond(7.0, 1.0, 0.0) == Approx(-0.3)); // defined at dt = 0
    CHECK(mass.respond(1.0, 1.0, 0.1) == Approx(1.0 - 0.15));
    // The implicit split: free velocity plus compliance times the percussion F dt.
    for (const LoadResponse& r : {servo, mass}) {
        CHECK(r.free_velocity(1.0, 0.1) + r.compliance(0.1) * (1.0 * 0.1) ==
              Approx(r.respond(1.0, 1.0, 0.1)));
    }
}

TEST_CASE("bodies and load-controlled walls read from the scene", "[core][boundary]") {
    const Scene<2> s = std::get<Scene<2>>(read_scene_text(lid_scene, "lid.toml"));
    REQUIRE(s.rigid_body_count() == 1);
    CHECK(s.bodies[0].control[0] == AxisControl::velocity);
    CHECK(s.bodies[0].control[1] == AxisControl::force);
    CHECK(s.bodies[0].servo_gain == 10.0);
    CHECK(s.grains.body == std::vector<std::int32_t>{-1, 0, 0});
    CHECK(s.boundary_grain(1));
    CHECK_FALSE(s.boundary_grain(0));
    REQUIRE(s.walls[1].load_controlled());
    CHECK(s.walls[1].area == 4.0); // the periodic length across it
    CHECK(s.walls[1].response().external == 8.0);

    const BoundaryMotion<2> boundary(s);
    CHECK(boundary.any_load_control());
    REQUIRE(boundary.grains_of(0).size() == 2);
    CHECK(boundary.arm(1) == Vec<2>(-0.5, 0.0));
    State<2> state = s.initial;
    boundary.start(state);
    // The servo's start: F_ext/g_p on its force axis, the imposed velocity on the other; the
    // body's grains take it.
    CHECK(state.body_velocity[0] == Vec<2>(0.5, -0.4));
    CHECK(state.velocity[2] == Vec<2>(0.5, -0.4));
    const std::vector<std::string> names = boundary.series_names();
    CHECK(names.front() == "wall_0_displacement");
    CHECK(std::find(names.begin(), names.end(), "body_0_torque") != names.end());
    CHECK(std::find(names.begin(), names.end(), "wall_1_load") != names.end());
}

TEST_CASE("bad boundary keys are errors naming the key", "[core][boundary]") {
    CHECK_THAT(boundary_error("body = 0\n[[grain]]\nposition = [1.5",
                              "body = 2\n[[grain]]\nposition = [1.5"),
               Catch::Contains("lid.toml:") &&
                   Catch::Contains("body = 2: must be an integer in [0, 0]"));
    CHECK_THAT(boundary_error("servo_gain = 10.0", "servo_gain = 10.0\nmass = 1.0"),
               Catch::Contains("[[body]] 0") && Catch::Contains("exactly one of servo_gain"));
    CHECK_THAT(boundary_error("servo_gain = 10.0", ""),
               Catch::Contains("exactly one of servo_gain"));
    CHECK_THAT(
        boundary_error("control = [\"velocity\", \"force\"]", "control = [\"velocity\", \"push\"]"),
        Catch::Contains("control") && Catch::Contains("axis y"));
    CHECK_THAT(boundary_error("velocity = [0.5, 0.0]", "velocity = [0.5, 1.0]"),
               Catch::Contains("the servo sets the velocity of force axis y"));
    CHECK_THAT(boundary_error("periodic = [true, false]", "periodic = [false, false]"),
               Catch::Contains("[[wall]] 1 pressure") &&
                   Catch::Contains("needs the axes across it periodic"));
    CHECK_THAT(boundary_error("mass = 3.0", ""), Catch::Contains("one of servo_gain"));
    CHECK_THAT(boundary_error("pressure = 2.0\nmass = 3.0", "mass = 3.0"),
               Catch::Contains("goes with pressure"));
    CHECK_THAT(boundary_error("normal = [0.0, -1.0]", "normal = [0.1, -1.0]"),
               Catch::Contains("cannot cut the periodic axis x"));
    CHECK_THAT(boundary_error("body = 0\n", "body = 0\nfixed = true\n"),
               Catch::Contains("cannot also be fixed"));
    CHECK_THAT(boundary_error("control = [\"velocity\", \"force\"]\nvelocity = [0.5, 0.0]\nforce = "
                              "[0.0, -4.0]\nservo_gain = 10.0",
                              "velocity = [0.5, 0.0]\nforce = [0.0, -4.0]"),
               Catch::Contains("applies to force axes"));
}

TEST_CASE("a body with no grain is an error at its table", "[core][boundary]") {
    std::string text = lid_scene;
    text.replace(text.find("body = 0\n"), 9, "");
    text.replace(text.find("body = 0\n"), 9, "");
    try {
        read_scene_text(text, "lid.toml");
        FAIL("no error");
    } catch (const SceneError& e) {
        CHECK_THAT(e.what(),
                   Catch::Contains("lid.toml:") && Catch::Contains("[[body]] 0 has no grain"));
    }
}

TEST_CASE("a [cell] reads, and its errors name the key", "[core][boundary][cell]") {
    const std::string cell_scene = R"(dimension = 2
duration = 1.0
[cell]
lower = [0.0, 0.0]
upper = [6.0, 8.0]
control = ["strain_rate", "stress"]
strain_rate = [0.1, 0.0]
stress = [0.0, 2.0]
stress_viscosity = 50.0
shear_rate = 0.5
[[grain]]
position = [1.0, 1.0]
diameter = 1.0
density = 1.0
)";
    const Scene<2> s = std::get<Scene<2>>(read_scene_text(cell_scene, "cell.toml"));
    CHECK(s.box.periodic[0]);
    CHECK(s.box.periodic[1]);
    CHECK(s.cell.control[1] == CellControl::stress);
    CHECK(s.cell.shear_rate == 0.5);
    CHECK(s.cell.moving());
    auto error = [&](const std::string& from, const std::string& to) {
        std::string text = cell_scene;
        text.replace(text.find(from), from.size(), to);
        try {
            read_scene_text(text, "cell.toml");
        } catch (const SceneError& e) {
            return std::string(e.what());
        }
        return std::string("(no error)");
    };
    CHECK_THAT(error("stress_viscosity = 50.0\n", ""),
               Catch::Contains("[cell] control") && Catch::Contains("stress_viscosity > 0"));
    CHECK_THAT(error("strain_rate = [0.1, 0.0]", "strain_rate = [0.1, 0.2]"),
               Catch::Contains("axis y is a stress axis"));
    CHECK_THAT(error("stress = [0.0, 2.0]", "stress = [1.0, 2.0]"),
               Catch::Contains("axis x is a strain-rate axis"));
    CHECK_THAT(error("[cell]", "[box]\nlower = [0.0, 0.0]\nupper = [6.0, 8.0]\n[cell]"),
               Catch::Contains("cell.toml:") && Catch::Contains("[cell] replaces [box]"));
    const std::string boxed = R"(dimension = 2
duration = 1.0
[box]
lower = [0.0, 0.0]
upper = [6.0, 8.0]
periodic = [true, false]
shear_rate = 0.1
)";
    try {
        read_scene_text(boxed, "box.toml");
        FAIL("no error");
    } catch (const SceneError& e) {
        CHECK_THAT(e.what(), Catch::Contains("box.toml:7") &&
                                 Catch::Contains("needs a periodic cell on every axis"));
    }
}
