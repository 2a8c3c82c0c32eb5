#include "problems/cli/measure_command.hpp"

#include "core/errors.hpp"
#include "core/run_reader.hpp"
#include "core/time_statistics.hpp"
#include "problems/cli/report_text.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <memory>
#include <span>

namespace grains {

namespace {

struct SeriesStatistics {
    std::string name;
    double start_time = 0.0;
    bool steady = false;    // MSER-5 found a start (or --from was given)
    double used_from = 0.0; // time of the first sample the mean uses
    bool valued = true;     // the series has a finite value at some instant
    BlockedMean mean;
};

std::string g(double x) {
    return report_text::number(x);
}

} // namespace

int measure_command(const MeasureCommand& command, std::ostream& out) {
    std::unique_ptr<RunReader> reader;
    try {
        reader = std::make_unique<RunReader>(command.run);
    } catch (const std::exception& e) {
        throw SceneError(command.run.string() + ": not a grains run file (" + e.what() + ")");
    }
    const std::vector<double> all_times = reader->read_series("time");
    std::vector<std::string> names = command.series;
    if (names.empty()) {
        for (const std::string& name : reader->series_names()) {
            if (name != "time") {
                names.push_back(name);
            }
        }
    }
    for (const std::string& name : names) {
        if (std::find(reader->series_names().begin(), reader->series_names().end(), name) ==
            reader->series_names().end()) {
            throw SceneError(command.run.string() + ": no series \"" + name +
                             "\" (grains measure --series takes the names of /series)");
        }
    }
    std::vector<SeriesStatistics> table;
    for (const std::string& name : names) {
        const TimedSeries series = finite_samples(all_times, reader->read_series(name));
        SeriesStatistics s;
        s.name = name;
        s.valued = !series.x.empty();
        double from = 0.0;
        if (command.from) {
            from = *command.from;
            s.steady = !series.time.empty() && series.time.back() >= from;
        } else {
            const SteadyStart steady = steady_start(series);
            from = steady.time;
            s.steady = steady.found;
        }
        const SeriesMean m = mean_from(series, from);
        s.start_time = m.start_time;
        s.used_from = m.used_from;
        s.mean = m.mean;
        table.push_back(s);
    }

    out << "run " << command.run.string() << " (" << reader->method() << ", " << all_times.size()
        << " rows to t = " << g(all_times.empty() ? 0.0 : all_times.back())
        << ", status: " << reader->status() << ")\n";
    out << "  series: where its steady state starts; its mean ± standard error (blocking) over "
           "the last 2^k samples of it; τ_int in output intervals\n";
    for (const SeriesStatistics& s : table) {
        if (!s.valued) {
            report_text::row(out, s.name, "no value at any instant (NaN throughout)", 22);
            continue;
        }
        std::string value =
            (command.from ? "from " + g(s.start_time)
                          : (s.steady ? "steady from " + g(s.start_time) + " (MSER-5)"
                                      : std::string("not steady (MSER-5)"))) +
            "; " + g(s.mean.mean) + " ± " + g(s.mean.standard_error) + " over t ≥ " +
            g(s.used_from) + " (" + std::to_string(s.mean.samples) + " samples), τ_int " +
            g(s.mean.correlation_time);
        if (!s.mean.converged) {
            value += "; error bar not converged (a lower bound)";
        }
        report_text::row(out, s.name, value, 22);
    }
    if (!command.csv.empty()) {
        std::ofstream csv(command.csv);
        csv.precision(17);
        csv << "series,steady_from,steady,used_from,mean,standard_error,samples,"
               "correlation_time,error_converged\n";
        for (const SeriesStatistics& s : table) {
            csv << s.name << ',' << s.start_time << ',' << (s.steady ? 1 : 0) << ',' << s.used_from
                << ',' << s.mean.mean << ',' << s.mean.standard_error << ',' << s.mean.samples
                << ',' << s.mean.correlation_time << ',' << (s.mean.converged ? 1 : 0) << '\n';
        }
        if (!csv) {
            throw std::runtime_error("cannot write " + command.csv.string());
        }
        out << "  table: " << command.csv.string() << '\n';
    }
    return 0;
}

} // namespace grains
