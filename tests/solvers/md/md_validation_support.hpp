#pragma once
// What the md validation tests share (validation/md/README.md lists the cases): loading a case's
// scene file with overrides, stepping md one step at a time, the overlap of a pair from the
// positions alone, a least-squares line, the series of the last advance by name, and running the
// grains program.
//
// The overlap is recomputed here from the state (h = R_i + R_j − |x_j − x_i|, or R − (x − p)·n
// on a wall) rather than read from md, so that the measurement of contact start and end does
// not trust the code under test.
#include "core/scene_reader.hpp"
#include "solvers/md/molecular_dynamics.hpp"
#include "tests/support/text_file.hpp"

#include <catch2/catch.hpp>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <sys/wait.h>
#include <unistd.h>
#include <vector>

namespace grains::md_validation {

inline std::filesystem::path case_file(const std::string& relative) {
    return std::filesystem::path(GRAINS_SOURCE_DIR) / "validation/md" / relative;
}

// The scene of validation/md/<relative>, with `--set` overrides; D must be its dimension.
template <int D>
Scene<D> load(const std::string& relative, const std::vector<std::string>& overrides = {}) {
    AnyScene any = read_scene_file(case_file(relative), overrides);
    REQUIRE(dimension_of(any) == D);
    return std::get<Scene<D>>(std::move(any));
}

// Overlap of grains i and j (no periodic shift), or of grain i and wall w.
template <int D>
double pair_overlap(const Scene<D>& scene, const State<D>& s, std::size_t i, std::size_t j) {
    return 0.5 * (scene.grains.diameter[i] + scene.grains.diameter[j]) -
           (s.position[j] - s.position[i]).norm();
}
template <int D>
double wall_overlap(const Scene<D>& scene, const State<D>& s, std::size_t i, std::size_t w) {
    return 0.5 * scene.grains.diameter[i] -
           (s.position[i] - s.wall_point[w]).dot(scene.walls[w].normal);
}

// The value of md's series `name` at the state of the last advance.
template <int D>
double series(const MolecularDynamics<D>& md, const std::string& name) {
    const std::vector<std::string> names = md.series_names();
    std::vector<double> values(names.size());
    md.series_values(values);
    for (std::size_t k = 0; k < names.size(); ++k) {
        if (names[k] == name) {
            return values[k];
        }
    }
    FAIL("md has no series " << name);
    return 0.0;
}

// One md step from the grid point k Δt to (k + 1) Δt.
template <int D>
void step_once(MolecularDynamics<D>& md, State<D>& s) {
    md.advance(s, static_cast<double>(md.steps() + 1) * md.model().timestep);
}

// Least-squares line y = intercept + slope t.
struct Line {
    double intercept = 0.0;
    double slope = 0.0;
};

inline Line fit_line(const std::vector<double>& t, const std::vector<double>& y) {
    const double n = static_cast<double>(t.size());
    double st = 0.0, sy = 0.0;
    for (std::size_t k = 0; k < t.size(); ++k) {
        st += t[k];
        sy += y[k];
    }
    const double tm = st / n, ym = sy / n;
    double stt = 0.0, sty = 0.0;
    for (std::size_t k = 0; k < t.size(); ++k) {
        stt += (t[k] - tm) * (t[k] - tm);
        sty += (t[k] - tm) * (y[k] - ym);
    }
    const double slope = sty / stt;
    return {ym - slope * tm, slope};
}

// A file path in this process's scratch directory (under the system's temporary directory).
inline std::filesystem::path scratch_path(const std::string& name) {
    const std::filesystem::path dir = std::filesystem::temp_directory_path() /
                                      ("grains_md_validation_" + std::to_string(getpid()));
    std::filesystem::create_directories(dir);
    return dir / name;
}

struct CliOutcome {
    int code = -1;
    std::string out;
    std::string err;
};

// Runs `grains ARGUMENTS`, capturing its exit code, standard output and standard error.
inline CliOutcome run_cli(const std::string& arguments) {
    const std::filesystem::path out = scratch_path("cli_stdout.txt");
    const std::filesystem::path err = scratch_path("cli_stderr.txt");
    const std::string command =
        std::string(GRAINS_CLI) + " " + arguments + " >" + out.string() + " 2>" + err.string();
    const int status = std::system(command.c_str());
    CliOutcome o;
    o.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    o.out = grains::test::read_text(out);
    o.err = grains::test::read_text(err);
    return o;
}

inline double relative_error(double measured, double expected) {
    return std::abs(measured - expected) / std::abs(expected);
}

} // namespace grains::md_validation
