// The grains program as a user meets it: exit codes, one-line errors, check's numbers.
#include "core/run_reader.hpp"
#include "tests/support/text_file.hpp"

#include <catch2/catch.hpp>

#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <regex>
#include <sstream>
#include <string>
#include <thread>

#include <spawn.h>
#include <sys/wait.h>

extern char** environ;

using grains::test::read_text;

namespace {

struct Outcome {
    int code = -1;
    std::string out;
    std::string err;
};

std::filesystem::path scratch(const std::string& name) {
    const std::filesystem::path dir =
        std::filesystem::temp_directory_path() / ("grains_cli_test_" + std::to_string(getpid()));
    std::filesystem::create_directories(dir);
    return dir / name;
}

Outcome run_cli(const std::string& arguments) {
    const std::filesystem::path out = scratch("stdout.txt"), err = scratch("stderr.txt");
    const std::string command =
        std::string(GRAINS_CLI) + " " + arguments + " >" + out.string() + " 2>" + err.string();
    const int status = std::system(command.c_str());
    Outcome o;
    o.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    o.out = read_text(out);
    o.err = read_text(err);
    return o;
}

std::filesystem::path write_scene(const std::string& name, const std::string& text) {
    const std::filesystem::path p = scratch(name);
    std::ofstream(p) << text;
    return p;
}

const std::filesystem::path design_example =
    std::filesystem::path(GRAINS_SOURCE_DIR) / "problems/scenes/design_example.toml";

std::string with(const std::string& from, const std::string& to) {
    std::string text = read_text(design_example);
    const std::size_t at = text.find(from);
    REQUIRE(at != std::string::npos);
    return text.replace(at, from.size(), to);
}

// The number printed after `label` on the report line that contains it.
double number_after(const std::string& report, const std::string& label) {
    const std::size_t at = report.find(label);
    REQUIRE(at != std::string::npos);
    std::istringstream line(report.substr(at + label.size()));
    double x = NAN;
    line >> x;
    return x;
}

// A grains process running in the background, its output in files.
struct Background {
    pid_t pid = -1;
    std::filesystem::path out, err;
};

Background start_cli(const std::string& name, const std::string& arguments) {
    Background b;
    b.out = scratch(name + ".stdout");
    b.err = scratch(name + ".stderr");
    // exec: the pid is grains' own, so that signals reach it and not the shell.
    const std::string command = "exec " + std::string(GRAINS_CLI) + " " + arguments + " >" +
                                b.out.string() + " 2>" + b.err.string();
    const char* argv[] = {"/bin/sh", "-c", command.c_str(), nullptr};
    REQUIRE(posix_spawn(&b.pid, "/bin/sh", nullptr, nullptr, const_cast<char**>(argv), environ) ==
            0);
    return b;
}

// Waits for the process; the exit code, or 128 + the signal that ended it.
Outcome wait_cli(const Background& b) {
    int status = 0;
    REQUIRE(waitpid(b.pid, &status, 0) == b.pid);
    Outcome o;
    o.code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
    o.out = read_text(b.out);
    o.err = read_text(b.err);
    return o;
}

// Polls the run file until it holds `frames` frames (a reader may open a run being written).
bool wait_for_frames(const std::filesystem::path& file, std::size_t frames) {
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
    while (std::chrono::steady_clock::now() < deadline) {
        try {
            if (grains::RunReader(file).frame_count() >= frames) {
                return true;
            }
        } catch (const std::exception&) {
            // Not created yet.
        }
        std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    return false;
}

// A run whose second frame is far away: md's two grains of the DESIGN.md example resting on
// their wall, one frame every 10⁴ time units (about 10⁸ steps, about a minute).
// ed: the elastic gas of validation/md/gas (1936 disks), about 130 time units a second.
std::string long_run(const std::string& method, const std::filesystem::path& out) {
    const std::filesystem::path scene =
        method == "ed" ? std::filesystem::path(GRAINS_SOURCE_DIR) / "validation/md/gas/gas_2d.toml"
                       : design_example;
    return "run " + scene.string() + " --method " + method + " --quiet --out " + out.string() +
           " --set duration=1e5 --set output_interval=1e4";
}

int lines(const std::string& s) {
    int n = 0;
    for (char c : s) {
        n += c == '\n';
    }
    return n;
}

} // namespace

TEST_CASE("grains check says what each generator made", "[problems][cli][generators]") {
    const Outcome o = run_cli("check " + (std::filesystem::path(GRAINS_SOURCE_DIR) /
                                          "problems/scenes/plane_shear_generated_2d.toml")
                                             .string());
    INFO(o.out << o.err);
    REQUIRE(o.code == 0);
    CHECK_THAT(o.out, Catch::Contains("grains                  1080"));
    CHECK_THAT(o.out, Catch::Contains("rough_wall: 40 grains (0–39), body 0"));
    CHECK_THAT(o.out, Catch::Contains("rough_wall: 40 grains (40–79), body 1"));
    CHECK_THAT(o.out, Catch::Contains("random: 1000 grains (80–1079), solid fraction "));
    // 1000 disks of mean E[d²] = 1 + 0.2²/3 in the 40 × 40 region: Φ = 0.497 to within the
    // statistics of the draws (see tests/core/scene_generators_test.cpp).
    CHECK(number_after(o.out, "solid fraction") == Approx(0.497).margin(0.015));
}

TEST_CASE("grains check prints ζ and τ_c of PHYSICS.md §1 for the DESIGN.md example",
          "[problems][cli]") {
    const Outcome o = run_cli("check " + design_example.string());
    INFO(o.out << o.err);
    REQUIRE(o.code == 0);
    // Equal disks of diameter 1 and density 1: m = π/4. e_N = 0.5, K_N = 1e5.
    const double m = std::numbers::pi / 4, kn = 1e5, e = 0.5;
    const double zeta =
        -std::log(e) / std::sqrt(std::numbers::pi * std::numbers::pi + std::log(e) * std::log(e));
    const double alpha_n = zeta * std::sqrt(2 * m * kn);
    const double tau_c =
        std::numbers::pi / std::sqrt(2 * kn / m - std::pow(alpha_n / m, 2)); // eq. 6
    // The report prints 6 significant digits.
    CHECK(number_after(o.out, "ζ = α_N/α_c") == Approx(zeta).epsilon(1e-5));
    CHECK(number_after(o.out, "α_N = ζ α_c") == Approx(alpha_n).epsilon(1e-5));
    CHECK(number_after(o.out, "τ_c") == Approx(tau_c).epsilon(1e-5));
    CHECK(o.out.find("grains                  2") != std::string::npos);
    CHECK(o.out.find("free") != std::string::npos);
    CHECK(o.err.empty());
}

TEST_CASE("bad scene files exit 1 with one line naming file:line:column and the key",
          "[problems][cli]") {
    struct Case {
        std::string name, text, expected;
    };
    const std::vector<Case> cases = {
        {"typo", with("kn = 1.0e5", "kn_ = 1.0e5"), ":10:1: [law] unknown key 'kn_'"},
        {"type", with("kn = 1.0e5", "kn = \"stiff\""),
         ":10:6: [law] kn = \"stiff\": expected a number > 0, found a string"},
        {"range", with("restitution = 0.5", "restitution = 1.5"),
         ":13:15: [law] restitution = 1.5: must be in [0, 1]"},
        {"malformed", with("kn = 1.0e5", "kn = = 1"), ":10:6: malformed TOML"},
    };
    for (const Case& c : cases) {
        const std::filesystem::path scene = write_scene(c.name + ".toml", c.text);
        for (const char* command : {"check ", "run --method free "}) {
            const Outcome o = run_cli(std::string(command) + scene.string());
            INFO(c.name << ": " << o.err);
            CHECK(o.code == 1);
            CHECK(lines(o.err) == 1);
            CHECK(o.err.rfind(scene.string() + c.expected, 0) == 0);
        }
    }
}

TEST_CASE("override errors exit 1 naming the override", "[problems][cli]") {
    const Outcome o = run_cli("check " + design_example.string() + " --set law.kn=-1");
    CHECK(o.code == 1);
    CHECK(o.err == "--set law.kn=-1: [law] kn = -1: must be > 0\n");
}

TEST_CASE("command-line mistakes exit 1", "[problems][cli]") {
    CHECK(run_cli("").code == 1);
    CHECK(run_cli("frobnicate").code == 1);
    CHECK(run_cli("run " + design_example.string()).code == 1); // no --method
    const Outcome unknown = run_cli("run " + design_example.string() + " --method nope");
    CHECK(unknown.code == 1);
    CHECK(unknown.err.find("unknown method 'nope' (available: free") != std::string::npos);
    const Outcome missing = run_cli("check /nonexistent.toml");
    CHECK(missing.code == 1);
    CHECK(missing.err == "/nonexistent.toml: cannot open the scene file\n");
    CHECK(run_cli("--version").code == 0);
    CHECK(run_cli("--help").code == 0);
}

TEST_CASE("grains run writes its HDF5 file and XDMF sidecar", "[problems][cli]") {
    const std::filesystem::path out = scratch("design.h5");
    const Outcome o =
        run_cli("run " + design_example.string() + " --method free --quiet --out " + out.string());
    INFO(o.out << o.err);
    CHECK(o.code == 0);
    CHECK(std::filesystem::exists(out));
    CHECK(std::filesystem::exists(scratch("design.xdmf")));
    CHECK(o.out.find("51 frames") != std::string::npos);
}

TEST_CASE("an output that cannot be written is a run failure, exit 2", "[problems][cli]") {
    const Outcome o = run_cli("run " + design_example.string() +
                              " --method free --quiet --out /nonexistent/dir/run.h5");
    CHECK(o.code == 2);
    CHECK(lines(o.err) == 1);
    CHECK(o.err.find("/nonexistent/dir/run.h5") != std::string::npos);
}

TEST_CASE("grains demo runs every method on the built-in scene", "[problems][cli]") {
    // The plane shear that follows takes most of a minute: `./setup.sh demo` runs it; here its
    // scene is checked (below) and the collision part run.
    const std::filesystem::path dir = scratch("demo");
    const Outcome o = run_cli("demo --quiet --no-shear --out " + dir.string());
    INFO(o.out << o.err);
    CHECK(o.code == 0);
    CHECK(std::filesystem::exists(dir / "demo-free.h5"));
    CHECK(o.out.find("final velocities") != std::string::npos);
    CHECK(o.out.find("plane shear") == std::string::npos);
}

TEST_CASE("the demo's plane shear: two rough walls as bodies around a generated flow",
          "[problems][cli]") {
    const std::filesystem::path scene =
        std::filesystem::path(GRAINS_SOURCE_DIR) / "problems" / "scenes" / "plane_shear_demo.toml";
    const Outcome o = run_cli("check " + scene.string());
    INFO(o.out << o.err);
    CHECK(o.code == 0);
    CHECK(o.out.find("rough_wall: 16 grains (0–15), body 0") != std::string::npos);
    CHECK(o.out.find("rough_wall: 16 grains (16–31), body 1") != std::string::npos);
    CHECK(o.out.find("dense flow") != std::string::npos);
}

TEST_CASE("input that crashed or hung grains exits 1 with one line naming the key",
          "[problems][cli]") {
    SECTION("a table header nested 10⁵ deep (a stack overflow in toml++, exit 139)") {
        std::string header = "a";
        for (int k = 1; k < 30000; ++k) {
            header += ".a";
        }
        const std::filesystem::path scene =
            write_scene("deep.toml", "dimension = 2\nduration = 1\n[" + header + "]\n");
        const Outcome o = run_cli("check " + scene.string());
        CHECK(o.code == 1);
        CHECK(lines(o.err) == 1);
        CHECK(o.err.rfind(scene.string() + ":3:129: nesting deeper than 64 levels", 0) == 0);
    }
    struct Case {
        std::string set, expected;
    };
    const std::vector<Case> cases = {
        {"output_interval=5e-324", "output_interval = 5e-324: gives inf output frames"},
        {"grain.99999999999999999999.diameter=1",
         "index 99999999999999999999 of [[grain]] is out of range: there are 2 entries (indices "
         "0 … 1)"},
        {"grain.0.diameter=1e-308", "[[grain]] 0 diameter = 1e-308: with density 1 gives a mass "
                                    "of 0"},
        {"cd.timestep=0", "[cd] timestep = 0: must be > 0"},
        {"md.skin=1e5", "[md] skin = 1e5: must be below L/2 − d_max = 9"},
        {"grain.0.velocity=[-1e308,0]", "[[grain]] 0 velocity = [-1e308,0]: gives a kinetic "
                                        "energy of inf: |velocity| must stay below"},
    };
    for (const Case& c : cases) {
        for (const char* command : {"check ", "run --quiet --method ed ",
                                    "run --quiet --method cd ", "run --quiet --method md "}) {
            const bool run = std::string(command) != "check ";
            const Outcome o =
                run_cli(std::string(command) + design_example.string() + " --set " + c.set +
                        (run ? " --out " + scratch("refused.h5").string() : ""));
            INFO(command << c.set << ": " << o.err);
            CHECK(o.code == 1);
            CHECK(lines(o.err) == 1);
            CHECK(o.err.rfind("--set " + c.set + ": " + c.expected, 0) == 0);
        }
    }
}

TEST_CASE("a velocity that leaves the periodic box in one step is a run failure, exit 2",
          "[problems][cli]") {
    for (const char* method : {"cd", "free"}) {
        const Outcome o =
            run_cli("run --quiet --method " + std::string(method) + " " + design_example.string() +
                    " --set grain.0.velocity=[-1e150,0]" + " --out " + scratch("fast.h5").string());
        INFO(method << ": " << o.out << o.err);
        CHECK(o.code == 2);
        CHECK(o.err.find("grains: run failed: a grain reached") != std::string::npos);
        CHECK(o.err.find("the run diverged") != std::string::npos);
        CHECK(o.out.find("FAILED") != std::string::npos);
    }
}

TEST_CASE("grains check warns of a run of more than 10⁸ steps", "[problems][cli]") {
    const Outcome light = run_cli("check " + design_example.string() +
                                  " --set grain.0.density=1e-300 --set grain.1.density=1e-300");
    INFO(light.out << light.err);
    CHECK(light.code == 0);
    CHECK(light.out.find("md would take 3.92") != std::string::npos);
    CHECK(light.out.find("steps (duration / timestep): above 1e+08") != std::string::npos);
    const Outcome stiff = run_cli("check " + design_example.string() + " --set law.kn=1e30");
    CHECK(stiff.out.find("md would take 1.24") != std::string::npos);
    const Outcome heavy = run_cli("check " + design_example.string() + " --set gravity=[0,-1e308]");
    CHECK(heavy.out.find("ed: the duration is 5e+152 times the time a grain takes to cross its "
                         "diameter (1e-154)") != std::string::npos);
    const Outcome fine = run_cli("check " + design_example.string());
    CHECK(fine.out.find("would take") == std::string::npos);
}

TEST_CASE("grains check lists what each method ignores", "[problems][cli]") {
    const Outcome o = run_cli("check " + design_example.string() +
                              " --set law.cohesion_force=1 --set law.cohesion_range=0.01");
    INFO(o.out << o.err);
    CHECK(o.code == 0);
    const std::size_t section = o.out.find("ignored inputs\n");
    REQUIRE(section != std::string::npos);
    const std::string ignored = o.out.substr(section);
    CHECK(ignored.find("  md                      [law] cohesion_force, cohesion_range") !=
          std::string::npos);
    CHECK(ignored.find("  ed                      [law] cohesion_force, cohesion_range") !=
          std::string::npos);
    CHECK(ignored.find("  cd                      [law] stiffness") != std::string::npos);
    CHECK(ignored.find("cd                      [law] cohesion_force") == std::string::npos);
}

TEST_CASE("a state that turns non-finite within a cd step is a run failure, exit 2",
          "[problems][cli]") {
    // A wall at 1e308 meets a rigid grain: the percussion overflows within the step, before
    // the driver's check at the output instant; the neighbour search must not see it as input.
    const Outcome o =
        run_cli("run --quiet --method cd " + design_example.string() +
                " --set wall.0.velocity=[0,1e308] --out " + scratch("wall.h5").string());
    INFO(o.out << o.err);
    CHECK(o.code == 2);
    CHECK(o.err.find("grains: run failed: grain 0 has a non-finite position") != std::string::npos);
    CHECK(o.err.find("the run diverged") != std::string::npos);
}

TEST_CASE("an output on a full disk is a run failure with one line, exit 2", "[problems][cli]") {
    // /dev/full: every write fails with ENOSPC. HDF5 used to print ~100 lines of its error
    // stack and crash at exit (SIGSEGV) on the file it could not close.
    const Outcome o =
        run_cli("run " + design_example.string() + " --method free --quiet --out /dev/full");
    INFO(o.err);
    CHECK(o.code == 2);
    CHECK(lines(o.err) == 1);
    CHECK(o.err.find("/dev/full") != std::string::npos);
    CHECK(o.err.find("No space left on device") != std::string::npos);
}

TEST_CASE("a second run given the same --out is refused, exit 2; the first completes",
          "[problems][cli][lock]") {
    const std::filesystem::path out = scratch("shared.h5");
    std::filesystem::remove(out);
    const Background first =
        start_cli("lock_first", "run " + design_example.string() + " --method md --quiet --out " +
                                    out.string() +
                                    " --set duration=300 --set "
                                    "output_interval=1");
    REQUIRE(wait_for_frames(out, 2));
    const Outcome second =
        run_cli("run " + design_example.string() + " --method cd --quiet --out " + out.string());
    const Outcome o = wait_cli(first);
    INFO(second.err << o.err);
    CHECK(second.code == 2);
    CHECK(lines(second.err) == 1);
    CHECK(second.err.find("is being written by another run") != std::string::npos);
    CHECK(o.code == 0);
    const grains::RunReader run(out);
    CHECK(run.status() == "completed");
    CHECK(run.method() == "md");
    CHECK(run.frame_count() == 301);
}

TEST_CASE("SIGTERM and SIGINT stop a run within a step: status interrupted, exit 143 and 130",
          "[problems][cli][signal]") {
    struct Case {
        std::string method;
        int signal;
        int code;
    };
    for (const Case& c :
         {Case{"md", SIGTERM, 143}, Case{"cd", SIGINT, 130}, Case{"ed", SIGTERM, 143}}) {
        const std::filesystem::path out = scratch("interrupted-" + c.method + ".h5");
        std::filesystem::remove(out);
        const Background b = start_cli("signal_" + c.method, long_run(c.method, out));
        REQUIRE(wait_for_frames(out, 1));
        std::this_thread::sleep_for(std::chrono::milliseconds(300));
        const auto sent = std::chrono::steady_clock::now();
        REQUIRE(kill(b.pid, c.signal) == 0);
        const Outcome o = wait_cli(b);
        const double seconds =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - sent).count();
        INFO(c.method << ": " << o.out << o.err);
        CHECK(o.code == c.code);
        CHECK(seconds < 5.0); // a frame interval takes tens of seconds
        CHECK(lines(o.err) == 1);
        CHECK(o.err.find("interrupted by") != std::string::npos);
        const grains::RunReader run(out);
        CHECK(run.status() == "interrupted");
        // Frame 0, then the state the method stopped at, between the two output instants.
        REQUIRE(run.frame_count() == 2);
        CHECK(run.frame_time(1) > 0.0);
        CHECK(run.frame_time(1) < 1e4);
        CHECK(run.series_length() == 2);
        const grains::State<2> last = run.read_state<2>(1);
        CHECK(last.time == run.frame_time(1));
        CHECK(std::isfinite(last.position[0].x()));
    }
}

TEST_CASE("SIGTERM stops grains compare: the run being made is interrupted, exit 143",
          "[problems][cli][signal]") {
    const std::filesystem::path dir = scratch("compare_signal");
    std::filesystem::remove_all(dir);
    const Background b = start_cli("compare_signal",
                                   "compare " + design_example.string() +
                                       " --methods md,cd --no-plots --quiet --out " + dir.string() +
                                       " --set duration=1e5 --set output_interval=1e4");
    const std::filesystem::path md = dir / "design_example-md.h5";
    REQUIRE(wait_for_frames(md, 1));
    std::this_thread::sleep_for(std::chrono::milliseconds(300));
    REQUIRE(kill(b.pid, SIGTERM) == 0);
    const Outcome o = wait_cli(b);
    INFO(o.out << o.err);
    CHECK(o.code == 143);
    CHECK(lines(o.err) == 1);
    CHECK(o.err.find("grains: compare interrupted by SIGTERM during md") != std::string::npos);
    CHECK(grains::RunReader(md).status() == "interrupted");
    CHECK_FALSE(std::filesystem::exists(dir / "design_example-cd.h5"));
    CHECK_FALSE(std::filesystem::exists(dir / "report.md"));
}

TEST_CASE("grains solve: a file that is not HDF5 or not FCLib is bad input, exit 1",
          "[problems][cli]") {
    const std::filesystem::path text = write_scene("not_hdf5.hdf5", "not an HDF5 file\n");
    const Outcome not_hdf5 = run_cli("solve " + text.string());
    CHECK(not_hdf5.code == 1);
    CHECK(lines(not_hdf5.err) == 1);
    CHECK(not_hdf5.err.find("not an HDF5 file") != std::string::npos);

    // An HDF5 file that is no FCLib problem: a run file.
    const std::filesystem::path run = scratch("not_fclib.h5");
    REQUIRE(
        run_cli("run " + design_example.string() + " --method free --quiet --out " + run.string())
            .code == 0);
    const Outcome not_fclib = run_cli("solve " + run.string());
    CHECK(not_fclib.code == 1);
    CHECK(lines(not_fclib.err) == 1);
    CHECK(not_fclib.err.find("not an FCLib problem") != std::string::npos);

    const Outcome missing = run_cli("solve " + scratch("missing.hdf5").string());
    CHECK(missing.code == 1);
    CHECK(lines(missing.err) == 1);
}
