#include "problems/cli/solve_command.hpp"

#include "problems/cli/report_text.hpp"
#include "solvers/cd/apgd.hpp"
#include "solvers/cd/fclib_io.hpp"
#include "solvers/cd/solver.hpp"
#include "solvers/cd/sparse_problem.hpp"

#include <chrono>
#include <fstream>
#include <stdexcept>

namespace grains {

namespace {

template <int D>
cd::SolverStats solve(const cd::FclibProblem& fc, const SolveCommand& command,
                      std::ofstream* history) {
    cd::SparseProblem<D> problem(fc.contacts, fc.W, fc.q, fc.mu);
    std::vector<Vec<D>> r(fc.contacts, Vec<D>::Zero());
    cd::SolverSettings s;
    s.kind = command.solver == "apgd" ? cd::SolverKind::apgd : cd::SolverKind::nsgs;
    s.tolerance = command.tolerance;
    s.over_relaxation = command.over_relaxation;
    const auto t0 = std::chrono::steady_clock::now();
    if (history == nullptr) {
        s.max_iterations = command.max_iterations;
        if (s.kind == cd::SolverKind::apgd) {
            cd::ApgdWorkspace<D> w;
            return cd::apgd<D>(problem, problem.contacts(), r, s, w);
        }
        return cd::nsgs<D>(problem, problem.contacts(), r, s);
    }
    // With a history, one iteration at a time from the previous iterate (warm start), so that
    // the residual is recorded after each: for nsgs identical to a single run.
    *history << "iteration,residual,seconds\n";
    cd::SolverStats total;
    cd::ApgdWorkspace<D> w;
    s.max_iterations = 1;
    for (int it = 1; it <= command.max_iterations; ++it) {
        const cd::SolverStats one = s.kind == cd::SolverKind::apgd
                                        ? cd::apgd<D>(problem, problem.contacts(), r, s, w)
                                        : cd::nsgs<D>(problem, problem.contacts(), r, s);
        total.iterations = it;
        total.residual = one.residual;
        total.contact_updates += one.contact_updates;
        *history << it << ',' << one.residual << ','
                 << std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count()
                 << '\n';
        if (one.residual <= command.tolerance) {
            total.converged = true;
            break;
        }
    }
    return total;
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
    }
    const auto t0 = std::chrono::steady_clock::now();
    const cd::SolverStats stats =
        fc.dimension == 2 ? solve<2>(fc, command, history_file.is_open() ? &history_file : nullptr)
                          : solve<3>(fc, command, history_file.is_open() ? &history_file : nullptr);
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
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
    row(out, "time", number(seconds) + " s");
    row(out, "contact updates/s", number(static_cast<double>(stats.contact_updates) / seconds));
    return stats.converged ? 0 : 2;
}

} // namespace grains
