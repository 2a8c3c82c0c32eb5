// Every error path of the scene-file reader, and what a valid file gives.
#include "core/errors.hpp"
#include "core/scene_reader.hpp"

#include <catch2/catch.hpp>

#include <numbers>
#include <string>
#include <vector>

using namespace grains;

namespace {

// The DESIGN.md example scene, key for key.
const std::string design_example = R"(dimension = 2
duration = 0.05
output_interval = 1e-3
seed = 1
gravity = [0.0, -9.81]

[law]
normal = "linear"
kn = 1.0e5
kt = 5.0e4
friction = 0.3
restitution = 0.5
tangential_restitution = 0.0

[[grain]]
position = [0.0, 0.0]
velocity = [1.0, 0.0]
diameter = 1.0
density = 1.0

[[grain]]
position = [1.5, 0.0]
velocity = [-1.0, 0.0]
diameter = 1.0
density = 1.0

[[wall]]
point = [0.0, -5.0]
normal = [0.0, 1.0]
velocity = [0.0, 0.0]

[box]
lower = [-10.0, -5.0]
upper = [10.0, 5.0]
periodic = [true, false]

[md]
timestep = 0.0
[cd]
timestep = 1e-4
solver = "nsgs"
tolerance = 1e-10
max_iterations = 10000
[ed]
)";

std::string error_of(const std::string& text, std::vector<std::string> overrides = {}) {
    try {
        read_scene_text(text, "scene.toml", overrides);
    } catch (const SceneError& e) {
        return e.what();
    }
    return "(no error)";
}

// Replaces the first occurrence of `from` in the example.
std::string edited(const std::string& from, const std::string& to) {
    std::string text = design_example;
    const std::size_t at = text.find(from);
    REQUIRE(at != std::string::npos);
    return text.replace(at, from.size(), to);
}

bool one_line(const std::string& message) {
    return message.find('\n') == std::string::npos;
}

} // namespace

TEST_CASE("the DESIGN.md example reads with every key", "[core][scene_reader]") {
    const AnyScene any = read_scene_text(design_example, "scene.toml");
    REQUIRE(dimension_of(any) == 2);
    const Scene<2>& s = std::get<Scene<2>>(any);
    CHECK(s.duration == 0.05);
    CHECK(s.output_interval == 1e-3);
    CHECK(s.seed == 1);
    CHECK(s.gravity == Vec<2>(0.0, -9.81));
    CHECK(s.law.normal == NormalLaw::linear);
    CHECK(s.law.kn == 1e5);
    CHECK(s.law.tangential_stiffness() == 5e4);
    CHECK(s.law.friction == 0.3);
    CHECK(s.law.restitution == 0.5);
    CHECK(s.law.tangential_restitution == 0.0);
    REQUIRE(s.grain_count() == 2);
    CHECK(s.initial.position[1] == Vec<2>(1.5, 0.0));
    CHECK(s.initial.velocity[1] == Vec<2>(-1.0, 0.0));
    CHECK(s.grains.fixed == std::vector<std::uint8_t>{0, 0});
    CHECK(s.grains.mass[0] == Approx(std::numbers::pi / 4).epsilon(1e-15));
    CHECK(s.grains.inertia[0] == Approx(std::numbers::pi / 32).epsilon(1e-15));
    REQUIRE(s.wall_count() == 1);
    CHECK(s.walls[0].point == Vec<2>(0.0, -5.0));
    CHECK(s.walls[0].normal == Vec<2>(0.0, 1.0));
    CHECK(s.initial.wall_point[0] == Vec<2>(0.0, -5.0));
    CHECK(s.box.defined);
    CHECK(s.box.periodic[0]);
    CHECK_FALSE(s.box.periodic[1]);
    CHECK(s.md.timestep == 0.0);
    CHECK(s.cd.timestep == 1e-4);
    CHECK(s.cd.solver == "nsgs");
    CHECK(s.cd.tolerance == 1e-10);
    CHECK(s.cd.max_iterations == 10000);
    CHECK(s.source_text == design_example);
}

TEST_CASE("defaults of optional keys", "[core][scene_reader]") {
    const AnyScene any = read_scene_text(R"(dimension = 3
duration = 2.0
[[grain]]
position = [0, 0, 0]
diameter = 1
density = 2
)",
                                         "s.toml");
    REQUIRE(dimension_of(any) == 3);
    const Scene<3>& s = std::get<Scene<3>>(any);
    CHECK(s.output_interval == Approx(0.02));
    CHECK(s.seed == 1);
    CHECK(s.gravity == Vec<3>::Zero());
    CHECK(s.law.normal == NormalLaw::linear);
    CHECK_FALSE(s.law.has_kn());
    CHECK(s.law.poisson_ratio == 0.3);
    CHECK(s.law.friction == 0.0);
    CHECK(s.law.restitution == 1.0);
    CHECK(s.initial.velocity[0] == Vec<3>::Zero());
    CHECK(s.initial.angular_velocity[0] == Vec<3>::Zero());
    CHECK(s.initial.orientation[0].coeffs() == Eigen::Quaterniond::Identity().coeffs());
    CHECK_FALSE(s.box.defined);
    CHECK(s.cd.solver == "nsgs");
}

TEST_CASE("3D grains take spins as vectors and orientations as quaternions",
          "[core][scene_reader]") {
    const AnyScene any = read_scene_text(R"(dimension = 3
duration = 1.0
[law]
normal = "hertz"
youngs_modulus = 7e10
poisson_ratio = 0.25
[[grain]]
position = [0, 0, 0]
angular_velocity = [1, 2, 3]
orientation = [0, 0, 0, 2]
diameter = 1
density = 2
)",
                                         "s.toml");
    const Scene<3>& s = std::get<Scene<3>>(any);
    CHECK(s.law.normal == NormalLaw::hertz);
    CHECK(s.law.youngs_modulus == 7e10);
    CHECK(s.law.poisson_ratio == 0.25);
    CHECK(s.initial.angular_velocity[0] == Vec<3>(1, 2, 3));
    // [w, x, y, z] = [0, 0, 0, 2], normalised: a half turn about z.
    CHECK(s.initial.orientation[0].w() == 0.0);
    CHECK(s.initial.orientation[0].z() == 1.0);
}

TEST_CASE("malformed TOML names the line and column", "[core][scene_reader]") {
    const std::string m = error_of("dimension = 2\nduration = \n");
    CHECK(m.rfind("scene.toml:2:", 0) == 0);
    CHECK(m.find("malformed TOML") != std::string::npos);
    CHECK(one_line(m));
}

TEST_CASE("an unknown key is an error with a suggestion", "[core][scene_reader]") {
    SECTION("in [law]") {
        const std::string m = error_of(edited("kn = 1.0e5", "kn_ = 1.0e5"));
        CHECK(m.rfind("scene.toml:9:1: [law] unknown key 'kn_' (did you mean 'kn'?", 0) == 0);
        CHECK(m.find("allowed: normal, kn, kt") != std::string::npos);
        CHECK(one_line(m));
    }
    SECTION("at the top level") {
        const std::string m = error_of(edited("seed = 1", "sead = 1"));
        CHECK(m.rfind("scene.toml:4:1: unknown key 'sead' (did you mean 'seed'?", 0) == 0);
    }
    SECTION("an unknown table") {
        const std::string m = error_of(design_example + "[mdd]\ntimestep = 1\n");
        CHECK(m.find("unknown key 'mdd' (did you mean 'md'?") != std::string::npos);
    }
    SECTION("in [[grain]]") {
        const std::string m = error_of(edited("density = 1.0", "densty = 1.0"));
        CHECK(m == "scene.toml:19:1: [[grain]] 0 unknown key 'densty' (did you mean 'density'? "
                   "it is required)");
    }
    SECTION("in [[wall]], [box], [md], [cd], [ed]") {
        CHECK(error_of(edited("velocity = [0.0, 0.0]", "speed = [0.0, 0.0]"))
                  .find("[[wall]] 0 unknown key 'speed'") != std::string::npos);
        CHECK(error_of(edited("periodic =", "periodc =")).find("[box] unknown key 'periodc'") !=
              std::string::npos);
        CHECK(error_of(edited("timestep = 0.0", "time_step = 0.0"))
                  .find("[md] unknown key 'time_step'") != std::string::npos);
        CHECK(error_of(edited("solver = \"nsgs\"", "solvr = \"nsgs\""))
                  .find("[cd] unknown key 'solvr'") != std::string::npos);
        const std::string ed = error_of(design_example + "tcc = 1e-5\n");
        CHECK(ed.find("[ed] unknown key 'tcc' (did you mean 'tc'?") != std::string::npos);
        CHECK(ed.find("allowed: neighbours, skin, tc, max_collision_rate, "
                      "max_events_per_interval, frame_collisions, renumber_every") !=
              std::string::npos);
    }
}

TEST_CASE("a wrong type is an error naming the key and what was expected", "[core][scene_reader]") {
    SECTION("a string for a number") {
        const std::string m = error_of(edited("kn = 1.0e5", "kn = \"stiff\""));
        CHECK(m.rfind("scene.toml:9:6: [law] kn = \"stiff\": expected a number > 0, found a "
                      "string",
                      0) == 0);
        CHECK(one_line(m));
    }
    SECTION("a number for a vector") {
        CHECK(error_of(edited("gravity = [0.0, -9.81]", "gravity = -9.81"))
                  .rfind("scene.toml:5:11: gravity = -9.81: expected an array of 2 numbers, "
                         "found a number",
                         0) == 0);
    }
    SECTION("a vector of the wrong length") {
        CHECK(error_of(edited("position = [1.5, 0.0]", "position = [1.5, 0.0, 0.0]"))
                  .find("[[grain]] 1 position = [1.5, 0.0, 0.0]: expected an array of 2 "
                        "numbers (dimension 2), found 3") != std::string::npos);
    }
    SECTION("a string inside a vector") {
        CHECK(error_of(edited("upper = [10.0, 5.0]", "upper = [10.0, \"5\"]"))
                  .find("found a string in it") != std::string::npos);
    }
    SECTION("a float for an integer") {
        CHECK(error_of(edited("max_iterations = 10000", "max_iterations = 1e4"))
                  .find("[cd] max_iterations = 1e4: expected an integer in [1, 1000000000], "
                        "found a number") != std::string::npos);
    }
    SECTION("a number for a boolean") {
        CHECK(error_of(edited("periodic = [true, false]", "periodic = [1, false]"))
                  .find("[box] periodic") != std::string::npos);
        CHECK(error_of(edited("density = 1.0", "density = 1.0\nfixed = \"yes\""))
                  .find("[[grain]] 0 fixed = \"yes\": expected true or false") !=
              std::string::npos);
        CHECK(error_of(edited("timestep = 0.0", "timestep = 0.0\nallow_initial_overlap = 1"))
                  .find("[md] allow_initial_overlap = 1: expected true or false") !=
              std::string::npos);
    }
    SECTION("a table where an array of tables is expected") {
        CHECK(error_of("dimension = 2\nduration = 1\n[grain]\nposition = [0, 0]\n")
                  .find("grain = ") != std::string::npos);
        CHECK(error_of("dimension = 2\nduration = 1\n[grain]\nposition = [0, 0]\n")
                  .find("write [[grain]]") != std::string::npos);
    }
    SECTION("a value where a table is expected") {
        CHECK(error_of("dimension = 2\nduration = 1\nlaw = 3\n")
                  .find("law = 3: expected a table [law]") != std::string::npos);
    }
    SECTION("an unknown choice") {
        CHECK(error_of(edited("normal = \"linear\"", "normal = \"herz\""))
                  .rfind("scene.toml:8:10: [law] normal = \"herz\": must be one of \"linear\", "
                         "\"hertz\"",
                         0) == 0);
        CHECK(error_of(edited("solver = \"nsgs\"", "solver = \"pgs\""))
                  .find("must be one of \"nsgs\", \"apgd\"") != std::string::npos);
    }
}

TEST_CASE("values out of range are errors giving the allowed range", "[core][scene_reader]") {
    struct Case {
        std::string from, to, expected;
    };
    const std::vector<Case> cases = {
        {"dimension = 2", "dimension = 4", "dimension = 4: must be an integer in [2, 3]"},
        {"duration = 0.05", "duration = 0", "duration = 0: must be > 0"},
        {"duration = 0.05", "duration = -1", "duration = -1: must be > 0"},
        {"output_interval = 1e-3", "output_interval = 0", "output_interval = 0: must be > 0"},
        {"output_interval = 1e-3", "output_interval = 1", "must not exceed duration"},
        {"seed = 1", "seed = -3", "seed = -3: must be an integer in [0,"},
        {"kn = 1.0e5", "kn = -1", "[law] kn = -1: must be > 0"},
        {"kn = 1.0e5", "kn = 0", "[law] kn = 0: must be > 0"},
        {"kt = 5.0e4", "kt = -1", "[law] kt = -1: must be >= 0"},
        {"friction = 0.3", "friction = -0.1", "[law] friction = -0.1: must be >= 0"},
        {"restitution = 0.5", "restitution = 1.2", "restitution = 1.2: must be in [0, 1]"},
        {"restitution = 0.5", "restitution = -0.1", "restitution = -0.1: must be in [0, 1]"},
        {"tangential_restitution = 0.0", "tangential_restitution = -1.5", "must be in [-1, 1]"},
        {"diameter = 1.0", "diameter = 0", "[[grain]] 0 diameter = 0: must be > 0"},
        {"density = 1.0", "density = -2", "[[grain]] 0 density = -2: must be > 0"},
        {"timestep = 0.0", "timestep = -1e-3", "[md] timestep = -1e-3: must be >= 0"},
        {"timestep = 1e-4", "timestep = -1e-4", "[cd] timestep = -1e-4: must be > 0"},
        {"tolerance = 1e-10", "tolerance = 0", "[cd] tolerance = 0: must be > 0"},
        {"max_iterations = 10000", "max_iterations = 0", "must be an integer in [1,"},
        {"normal = [0.0, 1.0]", "normal = [0.0, 0.0]",
         "[[wall]] 0 normal = [0.0, 0.0]: must be a "
         "nonzero vector"},
        {"upper = [10.0, 5.0]", "upper = [10.0, -6.0]",
         "[box] upper = [10.0, -6.0]: must exceed "
         "lower on every axis (axis y)"},
        {"gravity = [0.0, -9.81]", "gravity = [0.0, inf]", "every component must be finite"},
    };
    for (const Case& c : cases) {
        const std::string m = error_of(edited(c.from, c.to));
        INFO(c.to << " → " << m);
        CHECK(m.find(c.expected) != std::string::npos);
        CHECK(m.rfind("scene.toml:", 0) == 0);
        CHECK(one_line(m));
    }
}

TEST_CASE("Hertz parameters: range and consistency with the normal law", "[core][scene_reader]") {
    const std::string hertz = R"(dimension = 3
duration = 1.0
[law]
normal = "hertz"
youngs_modulus = 7e10
poisson_ratio = 0.3
)";
    CHECK(error_of(hertz) == "(no error)");
    CHECK(error_of(hertz + "kn = 1e5\n")
              .find("[law] kn = 1e5: is a parameter of normal = \"linear\"") != std::string::npos);
    for (const char* nu : {"0.5", "0", "-0.1", "0.7"}) {
        std::string text = hertz;
        text.replace(text.find("0.3"), 3, nu);
        CHECK(error_of(text).find("poisson_ratio = " + std::string(nu)) != std::string::npos);
        CHECK(error_of(text).find("must be in (0, 0.5)") != std::string::npos);
    }
    std::string bad_e = hertz;
    bad_e.replace(bad_e.find("7e10"), 4, "-7");
    CHECK(error_of(bad_e).find("youngs_modulus = -7: must be > 0") != std::string::npos);
    CHECK(error_of(edited("kn = 1.0e5", "kn = 1.0e5\nyoungs_modulus = 1e9"))
              .find("is a parameter of normal = \"hertz\"") != std::string::npos);
}

TEST_CASE("[ed] keys: values, defaults, types and ranges", "[core][scene_reader]") {
    SECTION("defaults") {
        const AnyScene any = read_scene_text(design_example, "scene.toml");
        const Scene<2>& s = std::get<Scene<2>>(any);
        CHECK(s.ed.neighbours == EdNeighbours::automatic);
        CHECK(s.ed.skin < 0.0);
        CHECK(s.ed.tc == 0.0);
        CHECK(s.ed.max_collision_rate == 0.0);
        CHECK(s.ed.max_events_per_interval == 0);
        CHECK(s.ed.frame_collisions == 100000);
        CHECK(s.ed.renumber_every == 50);
    }
    SECTION("every key") {
        const AnyScene any = read_scene_text(
            design_example + "neighbours = \"lists\"\nskin = 0.4\ntc = 1e-5\n"
                             "max_collision_rate = 1e6\nmax_events_per_interval = 123\n"
                             "frame_collisions = 0\nrenumber_every = 0\n",
            "scene.toml");
        const Scene<2>& s = std::get<Scene<2>>(any);
        CHECK(s.ed.neighbours == EdNeighbours::lists);
        CHECK(s.ed.skin == 0.4);
        CHECK(s.ed.tc == 1e-5);
        CHECK(s.ed.max_collision_rate == 1e6);
        CHECK(s.ed.max_events_per_interval == 123);
        CHECK(s.ed.frame_collisions == 0);
        CHECK(s.ed.renumber_every == 0);
        const AnyScene cells = read_scene_text(design_example, "s.toml",
                                               std::vector<std::string>{"ed.neighbours=cells"});
        CHECK(std::get<Scene<2>>(cells).ed.neighbours == EdNeighbours::cells);
    }
    struct Case {
        std::string line, expected;
    };
    const std::vector<Case> cases = {
        {"neighbours = \"verlet\"",
         "[ed] neighbours = \"verlet\": must be one of \"auto\", \"cells\", \"lists\""},
        {"neighbours = 1",
         "[ed] neighbours = 1: expected one of \"auto\", \"cells\", \"lists\", found an integer"},
        {"skin = 0", "[ed] skin = 0: must be > 0"},
        {"skin = -0.1", "[ed] skin = -0.1: must be > 0"},
        {"skin = \"wide\"", "[ed] skin = \"wide\": expected a number > 0, found a string"},
        {"tc = -1e-6", "[ed] tc = -1e-6: must be >= 0"},
        {"tc = inf", "[ed] tc = inf: must be >= 0"},
        {"max_collision_rate = 0", "[ed] max_collision_rate = 0: must be > 0"},
        {"max_events_per_interval = 0", "[ed] max_events_per_interval = 0: must be an integer"},
        {"max_events_per_interval = 1.5",
         "[ed] max_events_per_interval = 1.5: expected an integer"},
        {"frame_collisions = -1", "[ed] frame_collisions = -1: must be an integer in [0,"},
        {"frame_collisions = true", "[ed] frame_collisions = true: expected an integer"},
        {"renumber_every = -1", "[ed] renumber_every = -1: must be an integer in [0,"},
    };
    for (const Case& c : cases) {
        const std::string m = error_of(design_example + c.line + "\n");
        INFO(c.line << " → " << m);
        CHECK(m.find(c.expected) != std::string::npos);
        CHECK(m.rfind("scene.toml:45:", 0) == 0); // the line after [ed], the last table
        CHECK(one_line(m));
    }
}

TEST_CASE("required keys", "[core][scene_reader]") {
    CHECK(error_of("duration = 1\n").rfind("scene.toml: missing required key 'dimension'", 0) == 0);
    CHECK(error_of("dimension = 2\n").find("missing required key 'duration'") != std::string::npos);
    const std::string m =
        error_of("dimension = 2\nduration = 1\n[[grain]]\nposition = [0, 0]\ndensity = 1\n");
    CHECK(m.rfind("scene.toml:3:1: [[grain]] 0 missing required key 'diameter'", 0) == 0);
    CHECK(error_of("dimension = 2\nduration = 1\n[[wall]]\npoint = [0, 0]\n")
              .find("[[wall]] 0 missing required key 'normal'") != std::string::npos);
    CHECK(error_of("dimension = 2\nduration = 1\n[box]\nlower = [0, 0]\n")
              .find("[box] missing required key 'upper'") != std::string::npos);
}

TEST_CASE("geometry checks against the periodic box", "[core][scene_reader]") {
    SECTION("a grain outside the box on a periodic axis") {
        const std::string m = error_of(edited("position = [1.5, 0.0]", "position = [10.0, 0.0]"));
        CHECK(m.find("[[grain]] 1 position = [10.0, 0.0]: must lie in the periodic box on "
                     "axis x: [-10, 10)") != std::string::npos);
    }
    SECTION("a periodic axis shorter than two diameters") {
        const std::string m = error_of(R"(dimension = 2
duration = 1
[box]
lower = [0, 0]
upper = [20, 10]
periodic = [true, true]
[[grain]]
position = [1, 1]
diameter = 6
density = 1
)");
        CHECK(m == "scene.toml:3:1: [box] periodic axis y has length 10: it must exceed twice the "
                   "largest diameter (12)");
    }
    SECTION("a wall across a periodic axis") {
        const std::string m = error_of(edited("normal = [0.0, 1.0]", "normal = [1.0, 1.0]"));
        CHECK(m.find("[[wall]] 0 normal = [1.0, 1.0]: a wall cannot cut the periodic axis x") !=
              std::string::npos);
    }
}

TEST_CASE("overrides given with --set go through the same checks", "[core][scene_reader]") {
    SECTION("values replace the file's") {
        const AnyScene any = read_scene_text(
            design_example, "scene.toml",
            std::vector<std::string>{"law.kn=2e5", "duration=0.1", "grain.1.fixed=true",
                                     "grain.1.velocity=[-2, 0]", "grain[0].diameter=0.5",
                                     "law.normal=linear", "cd.solver=apgd",
                                     "md.allow_initial_overlap=true"});
        const Scene<2>& s = std::get<Scene<2>>(any);
        CHECK(s.law.kn == 2e5);
        CHECK(s.duration == 0.1);
        CHECK(s.initial.velocity[1] == Vec<2>(-2.0, 0.0));
        CHECK(s.grains.diameter[0] == 0.5);
        CHECK(s.cd.solver == "apgd");
        CHECK(s.md.allow_initial_overlap);
        CHECK(s.overrides.size() == 8);
        CHECK(s.grains.fixed == std::vector<std::uint8_t>{0, 1});
    }
    SECTION("a missing table is created") {
        const AnyScene any = read_scene_text("dimension = 2\nduration = 1\n", "s.toml",
                                             std::vector<std::string>{"md.timestep=1e-5"});
        CHECK(std::get<Scene<2>>(any).md.timestep == 1e-5);
    }
    SECTION("an out-of-range value names the override") {
        CHECK(error_of(design_example, {"law.kn=-1"}) ==
              "--set law.kn=-1: [law] kn = -1: must be > 0");
    }
    SECTION("a typo names the override") {
        CHECK(error_of(design_example, {"law.kk=1"})
                  .rfind("--set law.kk=1: [law] unknown key 'kk'", 0) == 0);
    }
    SECTION("a wrong type names the override") {
        CHECK(error_of(design_example, {"duration=[1]"}) ==
              "--set duration=[1]: duration = [1]: expected a number > 0, found an array");
    }
    SECTION("malformed overrides") {
        CHECK(error_of(design_example, {"law.kn"}) == "--set law.kn: expected key=value");
        CHECK(error_of(design_example, {"law.kn="}) == "--set law.kn=: missing value after '='");
        CHECK(error_of(design_example, {"=3"}) == "--set =3: expected key=value");
        CHECK(error_of(design_example, {"law.kn=[1,"})
                  .rfind("--set law.kn=[1,: value is not "
                         "valid TOML",
                         0) == 0);
        CHECK(error_of(design_example, {"law..kn=1"}) ==
              "--set law..kn=1: empty component in key 'law..kn'");
        CHECK(error_of(design_example, {"grain.7.diameter=1"}) ==
              "--set grain.7.diameter=1: index 7 of [[grain]] is out of range: there are 2 "
              "entries (indices 0 … 1)");
        CHECK(error_of(design_example, {"law.3.kn=1"}) ==
              "--set law.3.kn=1: 'law' is not an array of tables ([[law]])");
        CHECK(error_of(design_example, {"duration.x=1"}) ==
              "--set duration.x=1: 'duration' is a value, not a table");
        CHECK(error_of(design_example, {"law=1"}) ==
              "--set law=1: 'law' is a table; set one of its keys");
        CHECK(error_of(design_example, {"grain[x].diameter=1"}) ==
              "--set grain[x].diameter=1: malformed index in 'grain[x]'");
        CHECK(error_of(design_example, {"grain.0=1"}) ==
              "--set grain.0=1: the key must end with a name, not an index");
    }
}

TEST_CASE("a scene file that cannot be opened", "[core][scene_reader]") {
    try {
        read_scene_file("/nonexistent/scene.toml");
        FAIL("no error");
    } catch (const SceneError& e) {
        CHECK(std::string(e.what()) == "/nonexistent/scene.toml: cannot open the scene file");
    }
}
