#include "problems/cli/solve_command.hpp"

#include "problems/cli/report_text.hpp"
#include "solvers/cd/apgd.hpp"
#include "solvers/cd/fclib_io.hpp"
#include "solvers/cd/solver.hpp"
#include "solvers/cd/sparse_problem.hpp"

#include <chrono>
#include <fstream>
#include <iomanip>
#include <stdexcept>

namespace grains {

namespace {

struct Solved {
    cd::SolverStats stats;
    double seconds = 0.0; // the solver alone: reading and assembling the problem left out
};

// With a history, the same single solve reports its residual at every iteration (the monitor):
// the CSV row of iteration k holds the time since the solve began.
template <int D>
Solved solve(const cd::FclibProblem& fc, const SolveCommand& command, std::ofstream* history) {
    cd::SparseProblem<D> problem(fc.contacts, fc.W, fc.q, fc.mu);
    std::vector<Vec<D>> r(fc.contacts, Vec<D>::Zero());
    cd::SolverSettings s;
    s.kind = command.solver == "apgd" ? cd::SolverKind::apgd : cd::SolverKind::nsgs;
    s.tolerance = command.tolerance;
    s.max_iterations = command.max_iterations;
    s.over_relaxation = command.over_relaxation;
    s.residual_interval = command.residual_interval;
    cd::ApgdWorkspace<D> w;
    const auto t0 = std::chrono::steady_clock::now();
    auto run = [&](auto&& monitor) {
        return s.kind == cd::SolverKind::apgd
                   ? cd::apgd<D>(problem, problem.contacts(), r, s, w, monitor)
                   : cd::nsgs<D>(problem, problem.contacts(), r, s, monitor);
    };
    Solved out;
    if (history == nullptr) {
        out.stats = run(cd::NoMonitor{});
    } else {
        *history << "iteration,residual,seconds\n";
        out.stats = run([&](int iteration, double residual) {
            const double t =
                std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
            *history << iteration << ',' << residual << ',' << t << '\n';
        });
    }
    out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return out;
}

} // namespace

int solve_command(const SolveCommand& command, std::ostream& out) {
    if (command.solver != "nsgs" && command.solver != "apgd") {
        throw std::invalid_argument("--solver must be nsgs or apgd");
    }
    const cd::FclibProblem fc = cd::read_fclib(command.problem);
    std::ofstream history_file;
    if (!command.history.empty()) {
        history_file.open(command.history);
        history_file << std::setprecision(17);
    }
    const Solved solved =
        fc.dimension == 2 ? solve<2>(fc, command, history_file.is_open() ? &history_file : nullptr)
                          : solve<3>(fc, command, history_file.is_open() ? &history_file : nullptr);
    const cd::SolverStats& stats = solved.stats;
    const double seconds = solved.seconds;
    using report_text::number;
    using report_text::row;
    out << "problem " << command.problem.string() << (fc.title.empty() ? "" : " (" + fc.title + ")")
        << '\n';
    row(out, "form",
        fc.assembled_from_global ? "global (local form assembled, W = Hᵀ M⁻¹ H)" : "local");
    row(out, "contacts", std::to_string(fc.contacts) + " (" + std::to_string(fc.dimension) + "D)");
    row(out, "solver", command.solver);
    row(out, "tolerance", number(command.tolerance));
    row(out, "iterations", std::to_string(stats.iterations));
    row(out, "residual", number(stats.residual));
    row(out, "converged", stats.converged ? "yes" : "no");
    row(out, "time", number(seconds) + " s (solver only)");
    row(out, "contact updates/s", number(static_cast<double>(stats.contact_updates) / seconds));
    return stats.converged ? 0 : 2;
}

} // namespace grains
