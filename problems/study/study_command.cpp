#include "problems/study/study_command.hpp"

#include "core/errors.hpp"
#include "core/run_reader.hpp"
#include "core/time_statistics.hpp"
#include "problems/cli/interrupt.hpp"
#include "problems/cli/report_text.hpp"
#include "problems/study/plot_study_script.hpp"
#include "problems/study/study_fit.hpp"
#include "problems/study/study_runs.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <fstream>
#include <limits>
#include <map>
#include <thread>

namespace grains {

namespace {

constexpr double nan = std::numeric_limits<double>::quiet_NaN();

std::string g(double x) {
    return report_text::number(x);
}

// A run measured in its steady state.
struct RunMeasure {
    bool measured = false; // the file could be read
    bool steady = false;   // every measured series settled
    double steady_from = 0.0;
    std::vector<std::string> unsettled;
    std::map<std::string, SeriesMean> means;
    std::map<std::string, double> last; // each series' last finite sample
};

RunMeasure measure_run(const Study& study, const StudyRun& run) {
    RunMeasure m;
    if (run.outcome != StudyRun::Outcome::completed && run.outcome != StudyRun::Outcome::reused) {
        return m;
    }
    const RunReader reader(run.file);
    const std::vector<double> time = reader.read_series("time");
    std::map<std::string, TimedSeries> series;
    for (const std::string& name : study.series) {
        const std::vector<std::string>& names = reader.series_names();
        if (std::find(names.begin(), names.end(), name) != names.end()) {
            series[name] = finite_samples(time, reader.read_series(name));
        }
    }
    m.measured = true;
    m.steady = true;
    if (study.steady_from) {
        m.steady_from = *study.steady_from;
    } else {
        bool any = false;
        for (const auto& [name, s] : series) {
            if (s.x.empty()) {
                continue;
            }
            const SteadyStart start = steady_start(s);
            if (!start.found) {
                m.unsettled.push_back(name);
                m.steady = false;
                continue;
            }
            m.steady_from = any ? std::max(m.steady_from, start.time) : start.time;
            any = true;
        }
        if (!any) {
            // Nothing settled: the second half, reported as unsteady.
            m.steady_from = time.empty() ? 0.0 : 0.5 * time.back();
        }
    }
    for (const auto& [name, s] : series) {
        m.means[name] = mean_from(s, m.steady_from);
        m.last[name] = s.x.empty() ? nan : s.x.back();
    }
    return m;
}

// A fit uses a run only where both its axes have settled (a point's value always has).
bool settled(const RunMeasure& m, const std::string& axis) {
    const std::string quantity = parse_study_axis(axis).quantity;
    return m.measured &&
           std::find(m.unsettled.begin(), m.unsettled.end(), quantity) == m.unsettled.end();
}

// The point's value that divides an axis (1 without one).
double axis_divisor(const Study& study, const StudyRun& run, const StudyAxis& a) {
    return a.divisor.empty() ? 1.0 : study.points[run.point].values.at(a.divisor);
}

// x or y of a fit for a run: a series' mean and error, or a point's value, over the divisor.
std::pair<double, double> axis_value(const Study& study, const StudyRun& run, const RunMeasure& m,
                                     const std::string& axis) {
    const StudyAxis a = parse_study_axis(axis);
    const double divisor = axis_divisor(study, run, a);
    if (a.quantity.rfind("values.", 0) == 0) {
        return {study.points[run.point].values.at(a.quantity.substr(7)) / divisor, 0.0};
    }
    const auto it = m.means.find(a.quantity);
    if (it == m.means.end() || it->second.mean.samples == 0) {
        return {nan, nan};
    }
    return {it->second.mean.mean / divisor, it->second.mean.standard_error / std::abs(divisor)};
}

// The last sample of an axis's series over its divisor (an arrest fit's criterion).
double axis_last(const Study& study, const StudyRun& run, const RunMeasure& m,
                 const std::string& axis) {
    const StudyAxis a = parse_study_axis(axis);
    const auto it = m.last.find(a.quantity);
    return it == m.last.end() ? nan : it->second / axis_divisor(study, run, a);
}

std::vector<std::string> value_names(const Study& study) {
    std::vector<std::string> names;
    for (const StudyPoint& p : study.points) {
        for (const auto& [name, v] : p.values) {
            if (std::find(names.begin(), names.end(), name) == names.end()) {
                names.push_back(name);
            }
        }
    }
    return names;
}

std::string outcome_text(const StudyRun& run) {
    switch (run.outcome) {
    case StudyRun::Outcome::completed:
        return "completed";
    case StudyRun::Outcome::reused:
        return "completed (earlier)";
    case StudyRun::Outcome::failed:
        return "failed";
    case StudyRun::Outcome::skipped:
        return "skipped";
    case StudyRun::Outcome::pending:
        return "not run";
    }
    return {};
}

void write_table_csv(const Study& study, const std::vector<StudyRun>& runs,
                     const std::vector<RunMeasure>& measures, const std::filesystem::path& file) {
    std::ofstream csv(file);
    csv.precision(17);
    const std::vector<std::string> values = value_names(study);
    csv << "point,method,status,steady,steady_from,seconds";
    for (const std::string& v : values) {
        csv << ",values." << v;
    }
    for (const std::string& s : study.series) {
        csv << ',' << s << ',' << s << "_se," << s << "_steady";
    }
    csv << '\n';
    for (std::size_t k = 0; k < runs.size(); ++k) {
        const StudyRun& run = runs[k];
        const RunMeasure& m = measures[k];
        csv << study.points[run.point].name << ',' << run.method << ',' << outcome_text(run) << ','
            << (m.steady ? 1 : 0) << ',' << m.steady_from << ',' << run.seconds;
        for (const std::string& v : values) {
            const auto& point_values = study.points[run.point].values;
            const auto it = point_values.find(v);
            csv << ',' << (it == point_values.end() ? nan : it->second);
        }
        for (const std::string& s : study.series) {
            const auto it = m.means.find(s);
            if (it == m.means.end() || it->second.mean.samples == 0) {
                csv << ",nan,nan,0";
            } else {
                csv << ',' << it->second.mean.mean << ',' << it->second.mean.standard_error << ','
                    << (settled(m, s) ? 1 : 0);
            }
        }
        csv << '\n';
    }
    if (!csv) {
        throw std::runtime_error("cannot write " + file.string());
    }
}

std::string table_markdown(const Study& study, const std::vector<StudyRun>& runs,
                           const std::vector<RunMeasure>& measures) {
    std::string md = "| point | method | status | steady from | time (s) |";
    std::string rule = "|---|---|---|---|---|";
    for (const std::string& s : study.series) {
        md += " " + s + " |";
        rule += "---|";
    }
    md += "\n" + rule + "\n";
    for (std::size_t k = 0; k < runs.size(); ++k) {
        const StudyRun& run = runs[k];
        const RunMeasure& m = measures[k];
        md += "| " + study.points[run.point].name + " | " + run.method + " | " + outcome_text(run) +
              " | " + (m.measured ? g(m.steady_from) : "—") + " | " +
              (run.seconds >= 0.0 ? g(run.seconds) : "—") + " |";
        for (const std::string& s : study.series) {
            const auto it = m.means.find(s);
            if (it == m.means.end() || it->second.mean.samples == 0) {
                md += " — |";
            } else {
                md += " " + g(it->second.mean.mean) + " ± " + g(it->second.mean.standard_error) +
                      (settled(m, s) ? "" : " (not settled)") + " |";
            }
        }
        md += '\n';
    }
    return md;
}

struct FitOutcome {
    std::size_t fit;
    std::string method;
    FitResult result;
    std::vector<FitPoint> points;
    std::vector<ArrestRun> arrest_runs; // an arrest fit's runs, each arrested or flowing
    std::vector<std::string> notes;
};

// An arrest fit's points: the thresholds between a method's arrested and flowing runs.
void arrest_points(const Study& study, const StudyFit& fit, const std::vector<StudyRun>& runs,
                   const std::vector<RunMeasure>& measures, FitOutcome& o) {
    for (std::size_t k = 0; k < runs.size(); ++k) {
        if (runs[k].method != o.method) {
            continue;
        }
        const double last = axis_last(study, runs[k], measures[k], fit.arrest_series);
        if (!measures[k].measured || !std::isfinite(last)) {
            o.notes.push_back(runs[k].name + ": no " + fit.arrest_series + ", left out");
            continue;
        }
        const double x = axis_value(study, runs[k], measures[k], fit.x).first;
        if ((fit.x_min && x < *fit.x_min) || (fit.x_max && x > *fit.x_max)) {
            continue;
        }
        o.arrest_runs.push_back(
            {x, axis_value(study, runs[k], measures[k], fit.y).first, last < fit.arrest_below});
    }
    ArrestThresholds thresholds = arrest_thresholds(o.arrest_runs);
    o.points = std::move(thresholds.points);
    o.notes.insert(o.notes.end(), thresholds.notes.begin(), thresholds.notes.end());
}

std::vector<FitOutcome> fit_all(const Study& study, const std::vector<StudyRun>& runs,
                                const std::vector<RunMeasure>& measures) {
    std::vector<FitOutcome> outcomes;
    for (std::size_t f = 0; f < study.fits.size(); ++f) {
        const StudyFit& fit = study.fits[f];
        for (const std::string& method : study.methods) {
            FitOutcome o{f, method, {}, {}, {}, {}};
            if (!fit.arrest_series.empty()) {
                arrest_points(study, fit, runs, measures, o);
                o.result = fit_law(fit.law, o.points, fit.start, fit.held);
                outcomes.push_back(std::move(o));
                continue;
            }
            std::vector<FitPoint>& points = o.points;
            for (std::size_t k = 0; k < runs.size(); ++k) {
                if (runs[k].method != method || !settled(measures[k], fit.x) ||
                    !settled(measures[k], fit.y)) {
                    continue;
                }
                const auto [x, sx] = axis_value(study, runs[k], measures[k], fit.x);
                const auto [y, sy] = axis_value(study, runs[k], measures[k], fit.y);
                if (!std::isfinite(x) || !std::isfinite(y) || (fit.x_min && x < *fit.x_min) ||
                    (fit.x_max && x > *fit.x_max)) {
                    continue;
                }
                points.push_back({x, y, sx, sy});
            }
            o.result = fit_law(fit.law, points, fit.start, fit.held);
            outcomes.push_back(std::move(o));
        }
    }
    return outcomes;
}

void write_fits_csv(const Study& study, const std::vector<FitOutcome>& fits,
                    const std::filesystem::path& file) {
    std::ofstream csv(file);
    csv.precision(17);
    csv << "fit,method,law,x,y,ok,parameter,value,error,reference,chi2,dof,points,scaled\n";
    for (const FitOutcome& o : fits) {
        const StudyFit& fit = study.fits[o.fit];
        for (std::size_t p = 0; p < fit.parameters.size(); ++p) {
            csv << '"' << fit.name << "\"," << o.method << ',' << fit_law_name(fit.law) << ','
                << fit.x << ',' << fit.y << ',' << (o.result.ok ? 1 : 0) << ',' << fit.parameters[p]
                << ',' << (o.result.ok ? o.result.parameters[p] : nan) << ','
                << (o.result.ok ? o.result.errors[p] : nan) << ','
                << (fit.reference.empty() ? nan : fit.reference[p]) << ',' << o.result.chi2 << ','
                << o.result.dof << ',' << o.result.points << ',' << (o.result.scaled ? 1 : 0)
                << '\n';
        }
    }
    if (!csv) {
        throw std::runtime_error("cannot write " + file.string());
    }
}

// Each fit's points as fitted, and an arrest fit's runs: DIR/fit-K-points.csv.
void write_fit_points(const std::vector<FitOutcome>& fits, const std::filesystem::path& dir) {
    for (std::size_t f = 0; !fits.empty() && f <= fits.back().fit; ++f) {
        const std::filesystem::path file = dir / ("fit-" + std::to_string(f + 1) + "-points.csv");
        std::ofstream csv(file);
        csv.precision(17);
        csv << "method,role,x,sx,y,sy\n";
        for (const FitOutcome& o : fits) {
            if (o.fit != f) {
                continue;
            }
            for (const FitPoint& q : o.points) {
                csv << o.method << ",fitted," << q.x << ',' << q.sx << ',' << q.y << ',' << q.sy
                    << '\n';
            }
            for (const ArrestRun& r : o.arrest_runs) {
                csv << o.method << ',' << (r.arrested ? "arrested," : "flowing,") << r.x << ",0,"
                    << r.y << ",0\n";
            }
        }
        if (!csv) {
            throw std::runtime_error("cannot write " + file.string());
        }
    }
}

std::string law_text(const StudyFit& fit) {
    const auto& p = fit.parameters;
    switch (fit.law) {
    case FitLaw::linear:
        return fit.y + " = " + p[0] + " + " + p[1] + " · " + fit.x;
    case FitLaw::proportional:
        return fit.y + " = " + p[0] + " · " + fit.x;
    case FitLaw::arrest:
        return fit.y + " = " + p[0] + " (" + p[1] + " − " + fit.x + ")/(" + fit.x + " − " + p[2] +
               ")";
    }
    return {};
}

std::string fits_markdown(const Study& study, const std::vector<FitOutcome>& fits) {
    std::string md;
    for (std::size_t f = 0; f < study.fits.size(); ++f) {
        const StudyFit& fit = study.fits[f];
        md += "### " + fit.name + "\n\n" + law_text(fit) + "\n\n";
        if (!fit.arrest_series.empty()) {
            md += "Points: per " + fit.y + ", the threshold in " + fit.x +
                  " between the runs arrested (last " + fit.arrest_series + " < " +
                  g(fit.arrest_below) + ") and those flowing; error bracket/√12.\n\n";
        }
        md += "| method | points | χ²/ν |";
        std::string rule = "|---|---|---|";
        for (const std::string& p : fit.parameters) {
            md += " " + p + " |";
            rule += "---|";
        }
        md += "\n" + rule + "\n";
        for (const FitOutcome& o : fits) {
            if (o.fit != f) {
                continue;
            }
            md += "| " + o.method + " | " + std::to_string(o.result.points) + " | ";
            if (!o.result.ok) {
                md += o.result.failure + " |";
                for (std::size_t p = 0; p < fit.parameters.size(); ++p) {
                    md += " — |";
                }
                md += '\n';
                continue;
            }
            md += (o.result.dof > 0 ? g(o.result.chi2 / static_cast<double>(o.result.dof)) : "—") +
                  (o.result.weighted ? "" : " (unweighted)") + " |";
            for (std::size_t p = 0; p < fit.parameters.size(); ++p) {
                md += " " + g(o.result.parameters[p]) +
                      (fit.held[p] ? " (held)" : " ± " + g(o.result.errors[p])) + " |";
            }
            md += '\n';
        }
        if (!fit.reference.empty()) {
            md += "| reference | | |";
            for (double r : fit.reference) {
                md += " " + g(r) + " |";
            }
            md += '\n';
        }
        for (const FitOutcome& o : fits) {
            if (o.fit != f || o.points.empty() || fit.arrest_series.empty()) {
                continue;
            }
            md += "\n" + o.method + " thresholds (" + fit.x + " ± error, " + fit.y + "):";
            for (const FitPoint& q : o.points) {
                md += " (" + g(q.x) + " ± " + g(q.sx) + ", " + g(q.y) + ")";
            }
            md += "\n";
            for (const std::string& note : o.notes) {
                md += "- " + o.method + ": " + note + "\n";
            }
        }
        md += "\n![" + fit.name + "](fit-" + std::to_string(f + 1) + ".png)\n\n";
    }
    return md;
}

bool draw_plots(const StudyCommand& command, const std::filesystem::path& dir, std::string& note) {
    const std::filesystem::path script = dir / "plot_study.py";
    {
        std::ofstream s(script);
        s << plot_script::plot_study;
    }
    const std::filesystem::path log = dir / "plot_study.log";
    const std::string line = command.python + " '" + script.string() + "' '" + dir.string() +
                             "' >'" + log.string() + "' 2>&1";
    if (std::system(line.c_str()) != 0) {
        note = "The plots could not be made (" + command.python +
               " with matplotlib is needed; see plot_study.log).";
        return false;
    }
    return true;
}

} // namespace

int study_command(const StudyCommand& command, std::ostream& out) {
    const Study study = read_study(command.study);
    const std::filesystem::path dir =
        command.directory.empty() ? std::filesystem::path(command.study.stem().string() + "-study")
                                  : command.directory;
    std::filesystem::create_directories(dir);
    std::vector<StudyRun> runs = plan_study_runs(study, dir);

    StudyRunOptions options;
    options.program =
        command.program.empty() ? std::filesystem::read_symlink("/proc/self/exe") : command.program;
    const int cores = std::max(1, static_cast<int>(std::thread::hardware_concurrency()));
    options.jobs = command.jobs > 0 ? command.jobs : cores;
    options.threads_per_run = std::max(1, cores / options.jobs);
    options.stop = &install_interrupt_handlers();
    options.quiet = command.quiet;
    const auto start = std::chrono::steady_clock::now();
    execute_study_runs(runs, options, out, std::filesystem::absolute(study.scene));
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    if (options.stop->load() != 0) {
        out << "study: interrupted; the same command resumes it (completed runs are kept)\n";
        return 128 + options.stop->load();
    }

    std::vector<RunMeasure> measures;
    for (const StudyRun& run : runs) {
        measures.push_back(measure_run(study, run));
    }
    write_table_csv(study, runs, measures, dir / "table.csv");
    const std::string table = table_markdown(study, runs, measures);
    std::ofstream(dir / "table.md") << table;
    const std::vector<FitOutcome> fits = fit_all(study, runs, measures);
    write_fits_csv(study, fits, dir / "fits.csv");
    write_fit_points(fits, dir);

    std::string plot_note;
    const bool plotted =
        command.plots && !study.fits.empty() && draw_plots(command, dir, plot_note);

    std::size_t ran = 0, reused = 0, failed = 0;
    double run_seconds = 0.0;
    for (const StudyRun& run : runs) {
        ran += run.outcome == StudyRun::Outcome::completed;
        reused += run.outcome == StudyRun::Outcome::reused;
        failed +=
            run.outcome == StudyRun::Outcome::failed || run.outcome == StudyRun::Outcome::skipped;
        if (run.outcome == StudyRun::Outcome::completed) {
            run_seconds += run.seconds;
        }
    }
    std::ofstream md(dir / "study.md");
    md << "# Study " << command.study.filename().string() << "\n\n";
    if (!study.description.empty()) {
        md << study.description << "\n\n";
    }
    md << "Scene `" << study.scene.string() << "`, methods";
    for (const std::string& m : study.methods) {
        md << " " << m;
    }
    md << ", " << study.points.size() << " points" << (study.chain ? ", chained" : "") << ".\n\n";
    md << "Wall time: " << g(seconds) << " s for " << ran << " runs (" << g(run_seconds)
       << " s of runs, " << options.jobs << " at a time, " << options.threads_per_run
       << " thread(s) each); " << reused << " runs kept from an earlier start.\n\n";
    md << "## Steady-state measurements\n\nMean ± standard error (blocking) over the steady "
          "part of each run (from the latest MSER-5 start of its series, or `steady_from`).\n\n"
       << table << "\n";
    for (std::size_t k = 0; k < runs.size(); ++k) {
        if (!runs[k].note.empty()) {
            md << "- " << runs[k].name << ": " << runs[k].note << "\n";
        }
        if (!measures[k].unsettled.empty()) {
            md << "- " << runs[k].name << ": not settled (MSER-5 with Geweke's check):";
            for (const std::string& name : measures[k].unsettled) {
                md << ' ' << name;
            }
            md << "\n";
        }
    }
    if (!study.fits.empty()) {
        md << "\n## Fits\n\nWeighted least squares with the effective variance of both error "
              "bars; errors scaled by √(χ²/ν) when χ²/ν > 1 (docs/study.md).\n\n"
           << fits_markdown(study, fits);
        if (!plotted && command.plots) {
            md << plot_note << "\n";
        }
    }
    if (!md) {
        throw std::runtime_error("cannot write " + (dir / "study.md").string());
    }
    out << "study: " << ran << " run, " << reused << " kept, " << failed << " failed or skipped in "
        << g(seconds) << " s; report " << (dir / "study.md").string() << '\n';
    return failed == 0 ? 0 : 2;
}

} // namespace grains
