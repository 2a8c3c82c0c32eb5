#pragma once
// `grains compare SCENE [--methods md,cd,ed] [--out DIR] [--reference M] [--grain K]`: one scene
// run with several methods on the same output instants (the scene's), and one report.
//
// For each requested method, in order: the registry says whether it can run the scene
// (solvers/registry.hpp, cannot_run: a scene it refuses, or a limit of its physics); if not, the
// report lists the method and the reason; otherwise the method runs to DIR/<stem>-<method>.h5
// and its run is measured from that file (problems/compare/run_measures.hpp). A run that fails
// (divergence, inelastic collapse) is listed with its failure and measured up to its last frame.
//
// DIR/report.md and DIR/report.html (self-contained) hold: the scene's derived numbers (the
// `grains check` report, and the dimensionless numbers of PHYSICS.md §3 where the scene defines
// them), the methods that ran and those that could not, a table of observables side by side,
// the relative differences to the reference method (default: the first that ran), the
// overlay plots that problems/compare/plot_runs.py draws from the run files (written to
// DIR/plot_runs.py and run with /usr/bin/python3; without Python, h5py or matplotlib the report
// says so and keeps its tables) and the force-chain picture of each run's last frame
// (problems/cli/picture_command.hpp). The derived numbers include the regime advisor's
// predicted I and κ (problems/cli/regime.hpp).
#include "core/scene_reader.hpp"
#include "core/time_statistics.hpp"

#include <filesystem>
#include <limits>
#include <optional>
#include <ostream>
#include <string>
#include <vector>

namespace grains {

struct CompareCommand {
    std::filesystem::path scene;
    std::vector<std::string> methods{"md", "cd", "ed"};
    std::filesystem::path directory;    // default: <scene stem>-compare
    std::string reference;              // default: the first method that ran
    std::vector<std::string> overrides; // --set key=value, applied for every method
    long grain = -1;                    // grain of the velocity plot; default: the fastest at t = 0
    std::string python = "/usr/bin/python3";
    bool plots = true;
    bool quiet = false;
};

// Dimensionless numbers of a scene (PHYSICS.md §3), each with its definition, or with the reason
// it is not defined for this scene. Used by the reports of compare and validate.
struct DerivedNumber {
    std::string name;
    std::string value; // formatted, or "—"
    std::string definition;
};

std::vector<DerivedNumber> derived_numbers(const AnyScene& scene);

// I and κ of a run (problems/cli/regime.hpp, docs/theory/regimes.md): the mean over the steady
// part of its inertial_number and pressure series (MSER-5 checked by Geweke's diagnostic, else
// the second half) with standard errors by blocking; κ from the mean pressure in the scene's
// formula, its error from P ± its standard error. Absent series: nullopt and NaN.
struct MeasuredRegime {
    std::optional<BlockedMean> inertial_number;
    std::optional<BlockedMean> pressure;
    double stiffness_number = std::numeric_limits<double>::quiet_NaN();
    double stiffness_error = std::numeric_limits<double>::quiet_NaN();
};

MeasuredRegime measured_regime(const AnyScene& scene, const std::filesystem::path& run);

// Writes problems/compare/plot_runs.py to dir/plot_runs.py and runs it with `python` on the run
// files, drawing its PNGs (kinetic_energy.png, …, profiles.png when every run has /profiles)
// into dir; false, with a note for the report, when it could not (no Python, h5py or
// matplotlib: dir/plot_runs.log says which). `grains validate` draws its profiles with it too.
bool draw_run_plots(const std::string& python, const std::filesystem::path& dir,
                    const std::vector<std::filesystem::path>& runs, long grain, std::string& note);

// Returns 0 when the report is written and at least one method ran to the end, 2 otherwise.
int compare_command(const CompareCommand& command, std::ostream& out);

} // namespace grains
