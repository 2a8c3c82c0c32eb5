#pragma once
// `grains measure RUN.h5 [--from T] [--series a,b,…] [--csv FILE]`: the statistics of the series
// of a run file, finished, failed or killed, without running anything: for each series, where
// its steady state starts (MSER-5, or --from), and the mean over the steady part with its
// standard error by blocking (core/time_statistics.hpp, docs/theory/statistics.md). Instants
// where a series has no value (NaN: a measurement without contacts or grains in its region)
// are left out of its statistics.
#include <filesystem>
#include <optional>
#include <ostream>
#include <string>
#include <vector>

namespace grains {

struct MeasureCommand {
    std::filesystem::path run;
    std::optional<double> from;      // start of the averages; default: each series' MSER-5 start
    std::vector<std::string> series; // default: every series but time
    std::filesystem::path csv;       // the table as CSV, if given
};

// Returns 0; a file that is not a run file, or a series it lacks, is bad input (SceneError).
int measure_command(const MeasureCommand& command, std::ostream& out);

} // namespace grains
