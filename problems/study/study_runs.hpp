#pragma once
// The runs of a study: one per point and method, each a `grains run` process writing
// DIR/runs/<point>-<method>.h5 (its output in .log beside it), run in parallel up to a number
// of jobs. With `chain`, a method's points run in their listed order, each starting from the
// previous point's last frame (the scene key `from`): the chains of different methods still
// run side by side.
//
// Resuming: a run whose file exists, is marked `completed` and was made with the same
// overrides is not run again, so that a killed study, started again with the same command,
// runs only what is missing. A run killed half-way (its file `running` or `interrupted`) is run
// again from its start.
#include "problems/study/study_file.hpp"

#include <atomic>
#include <filesystem>
#include <optional>
#include <ostream>
#include <string>
#include <vector>

namespace grains {

struct StudyRun {
    std::size_t point = 0;
    std::string method;
    std::string name;                   // <point>-<method>
    std::vector<std::string> overrides; // study, method, point, then `from` when chained
    std::optional<std::size_t> after;   // the run this one starts from
    std::filesystem::path file, log;
    // Outcome.
    enum class Outcome { pending, reused, completed, failed, skipped } outcome = Outcome::pending;
    std::string note;      // failure or reason skipped
    double seconds = -1.0; // wall time of the run (read back for a reused run; −1 unknown)
};

std::vector<StudyRun> plan_study_runs(const Study& study, const std::filesystem::path& directory);

struct StudyRunOptions {
    std::filesystem::path program; // the grains executable
    int jobs = 1;
    int threads_per_run = 1;
    const std::atomic<int>* stop = nullptr; // SIGINT/SIGTERM flag: no new runs, children told
    bool quiet = false;
};

// Runs what is not done yet; returns when every run has an outcome (or a stop was requested:
// the runs not started stay pending).
void execute_study_runs(std::vector<StudyRun>& runs, const StudyRunOptions& options,
                        std::ostream& out, const std::filesystem::path& scene);

} // namespace grains
