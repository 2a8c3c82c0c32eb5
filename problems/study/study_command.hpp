#pragma once
// `grains study STUDY.toml [--out DIR] [--jobs N]`: one scene run over the study's points by its
// methods (problems/study/study_runs.hpp), each run measured in its steady state, the seed's
// laws fitted per method (problems/study/study_fit.hpp), and a report (docs/study.md):
//
//   DIR/runs/<point>-<method>.h5, .log, .seconds   the runs, their output, their wall time
//   DIR/table.csv, DIR/table.md    one row per run: the steady-state mean ± standard error of
//                                  every measured series, the point's values, the run's time
//   DIR/fits.csv                   one row per fit, method and parameter
//   DIR/study.md                   description, table, fits beside their reference values,
//                                  plots (DIR/fit-K.png, drawn by DIR/plot_study.py with
//                                  /usr/bin/python3, matplotlib) and where the time went
//
// Steady state of a run: from `steady_from` if the study gives it, else from the latest of its
// series' MSER-5 starts (core/time_statistics.hpp), so that every quantity of a row is averaged
// over the same instants; a run where some series has not settled is marked unsteady and left
// out of the fits.
#include <filesystem>
#include <ostream>
#include <string>

namespace grains {

struct StudyCommand {
    std::filesystem::path study;
    std::filesystem::path directory; // default: <study stem>-study beside the current directory
    int jobs = 0;                    // parallel runs; default: one per core
    std::filesystem::path program;   // the grains program the runs use; default: this one
    std::string python = "/usr/bin/python3";
    bool plots = true;
    bool quiet = false;
};

// 0 when every run completed and the report is written; 2 when some run failed (the report
// then says which, and is written from the others); a bad study file is a SceneError.
int study_command(const StudyCommand& command, std::ostream& out);

} // namespace grains
