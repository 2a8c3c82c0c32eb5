#pragma once
// `grains solve PROBLEM.hdf5 --solver nsgs|apgd [--tolerance T] [--max-iterations N]`: solves an
// FCLib frictional contact problem with one of cd's solvers and prints the contacts, the
// iterations, the residual (Siconos' normalised natural map) and the time of the solver.
#include <filesystem>
#include <ostream>
#include <string>

namespace grains {

struct SolveCommand {
    std::filesystem::path problem;
    std::string solver = "nsgs";
    double tolerance = 1e-8;
    int max_iterations = 100000;
    double over_relaxation = 1.0;
    int residual_interval = 1;     // iterations between two residual checks (and the last one)
    std::filesystem::path history; // CSV of residual against iteration and time, if given
};

// Returns the exit code: 0 converged, 2 not converged (the figures are printed either way).
int solve_command(const SolveCommand& command, std::ostream& out);

} // namespace grains
