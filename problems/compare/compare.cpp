#include "problems/compare/compare.hpp"

#include "core/errors.hpp"
#include "core/run_loop.hpp"
#include "core/run_reader.hpp"
#include "core/time_statistics.hpp"
#include "laws/linear_dashpot.hpp"
#include "problems/cli/check_report.hpp"
#include "problems/cli/interrupt.hpp"
#include "problems/cli/picture_command.hpp"
#include "problems/cli/progress_line.hpp"
#include "problems/cli/regime.hpp"
#include "problems/cli/report_text.hpp"
#include "problems/compare/plot_script.hpp"
#include "problems/compare/run_measures.hpp"
#include "problems/report/report_document.hpp"
#include "solvers/registry.hpp"

#include <algorithm>
#include <cmath>
#include <csignal>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <optional>
#include <span>
#include <sstream>
#include <variant>

namespace grains {

namespace {

std::string g(double x) {
    return report_text::number(x);
}

struct Outcome {
    std::string method;
    std::string reason; // non-empty: could not run
    bool ran = false;
    RunSummary summary;
    RunMeasures measures;
    std::filesystem::path file;
};

double mean_of(const std::vector<double>& x) {
    double s = 0.0;
    for (double v : x) {
        s += v;
    }
    return x.empty() ? 0.0 : s / static_cast<double>(x.size());
}

template <int D>
std::vector<DerivedNumber> numbers(const Scene<D>& scene) {
    std::vector<DerivedNumber> out;
    const LawParameters& law = scene.law;
    out.push_back({"e_N", g(law.restitution), "normal restitution"});
    if (law.normal == NormalLaw::linear && law.has_kn()) {
        out.push_back({"ζ", g(linear_dashpot::damping_ratio(law.restitution)),
                       "α_N/α_c = −ln e_N / √(π² + ln² e_N) (linear law)"});
    }
    out.push_back({"e_T", g(law.tangential_restitution), "tangential restitution (cd, ed)"});
    out.push_back({"μ", g(law.friction), "Coulomb friction"});
    const double m = mean_of(scene.grains.mass);
    const double d = mean_of(scene.grains.diameter);
    const double weight = m * scene.gravity.norm();
    const bool rigid_only = law.normal == NormalLaw::linear && !law.has_kn();
    if (rigid_only) {
        out.push_back({"κ", "∞", "no stiffness given: rigid grains only (cd, ed)"});
    } else if (weight > 0.0) {
        // P: the weight of one grain over its cross-section d^(D−1), the pressure under one layer.
        const double pressure = weight / std::pow(d, D - 1);
        if (law.normal == NormalLaw::linear) {
            out.push_back({"κ (gravity)", g(law.kn / (pressure * std::pow(d, D - 2))),
                           "k_n/(P d^(D−2)), P = m g/d^(D−1) the pressure under one layer of mean "
                           "grains (k_n d/(m g))"});
        } else {
            out.push_back({"κ (gravity)", g(std::pow(law.youngs_modulus / pressure, 2.0 / 3.0)),
                           "(E/P)^(2/3), P = m g/d² the pressure under one layer"});
        }
    }
    double v_max = 0.0;
    for (const Vec<D>& v : scene.initial.velocity) {
        v_max = std::max(v_max, v.norm());
    }
    if (!rigid_only && law.normal == NormalLaw::linear && v_max > 0.0) {
        // δ_max = v √(m*/k_n) for an undamped collision at relative speed v = 2 v_max, m* = m/2.
        const double delta = 2.0 * v_max * std::sqrt(0.5 * m / law.kn);
        out.push_back({"κ (impact)", g(std::pow(d / delta, 2)),
                       "(d/δ_max)², δ_max = v √(m*/k_n) at the largest approach speed 2 max|v| = " +
                           g(2.0 * v_max)});
    }
    // The regime advisor's numbers from the imposed pressure and shear (docs/theory/regimes.md).
    const Regime regime = classify_regime(regime_inputs<D>(scene));
    for (const RegimeNumber* n : {&regime.inertial_number, &regime.stiffness_number}) {
        if (n->known()) {
            out.push_back({n->name + " (predicted)", g(n->value), n->formula + "; " + n->note});
        } else if (!std::isinf(n->value)) {
            out.push_back({n->name + " (predicted)", "—", n->formula + ": " + n->note});
        }
    }
    if (regime.flow != FlowRegime::unknown) {
        out.push_back({"regime", regime.flow_text, regime.rigidity_text});
    }
    return out;
}

template <int D>
long fastest_grain(const Scene<D>& scene) {
    long best = 0;
    double speed = -1.0;
    for (std::size_t i = 0; i < scene.grain_count(); ++i) {
        const double v = scene.initial.velocity[i].norm();
        if (v > speed && !scene.boundary_grain(i)) {
            speed = v;
            best = static_cast<long>(i);
        }
    }
    return best;
}

template <int D>
Outcome run_one(const Scene<D>& scene, const std::string& name, const std::filesystem::path& file,
                bool quiet) {
    Outcome o;
    o.method = name;
    o.file = file;
    o.reason = cannot_run<D>(name, scene);
    if (!o.reason.empty()) {
        return o;
    }
    std::unique_ptr<Method<D>> method = make_method<D>(name, scene);
    ProgressLine progress(method->name(), scene.duration, !quiet);
    RunOptions options;
    options.output = file;
    options.progress = [&progress](double t) { progress.update(t); };
    options.stop = &install_interrupt_handlers();
    set_stage_methods(options, name);
    RunResult<D> result = run<D>(scene, *method, options);
    progress.finish();
    o.ran = true;
    o.summary = result.summary;
    o.measures = measure_run(file);
    return o;
}

std::string vector_text(const std::vector<double>& v) {
    std::string s = "(";
    for (std::size_t a = 0; a < v.size(); ++a) {
        s += (a ? ", " : "") + g(v[a]);
    }
    return s + ")";
}

// One table row: a name and a value per method that ran.
struct Row {
    std::string name;
    std::vector<std::string> text;
    std::vector<std::vector<double>> values; // numbers compared with the reference
};

std::vector<Row> observables(const std::vector<const Outcome*>& ran) {
    std::vector<Row> rows;
    auto add = [&](const std::string& name, auto text, auto values) {
        Row r{name, {}, {}};
        for (const Outcome* o : ran) {
            r.text.push_back(text(*o));
            r.values.push_back(values(*o));
        }
        rows.push_back(std::move(r));
    };
    using V = std::vector<double>;
    add(
        "status", [](const Outcome& o) { return o.measures.status; },
        [](const Outcome&) { return V{}; });
    add(
        "final time", [](const Outcome& o) { return g(o.measures.final_time); },
        [](const Outcome& o) { return V{o.measures.final_time}; });
    add(
        "kinetic energy (final)", [](const Outcome& o) { return g(o.measures.kinetic_energy); },
        [](const Outcome& o) { return V{o.measures.kinetic_energy}; });
    add(
        "momentum (final)", [](const Outcome& o) { return vector_text(o.measures.momentum); },
        [](const Outcome& o) { return o.measures.momentum; });
    const std::size_t n = ran.front()->measures.velocities.size();
    for (std::size_t i = 0; i < n; ++i) {
        add(
            "velocity of grain " + std::to_string(i) + " (final)",
            [i](const Outcome& o) {
                return i < o.measures.velocities.size() ? vector_text(o.measures.velocities[i])
                                                        : std::string("—");
            },
            [i](const Outcome& o) {
                return i < o.measures.velocities.size() ? o.measures.velocities[i] : V{};
            });
    }
    add(
        "Σ|F| over contacts (time average of the frames)",
        [](const Outcome& o) { return g(o.measures.total_contact_force); },
        [](const Outcome& o) { return V{o.measures.total_contact_force}; });
    add(
        "mean |F| per contact (last frame)",
        [](const Outcome& o) { return g(o.measures.mean_force_per_contact); },
        [](const Outcome& o) { return V{o.measures.mean_force_per_contact}; });
    add(
        "load on the walls Σ F·n (time average)",
        [](const Outcome& o) { return g(o.measures.wall_force); },
        [](const Outcome& o) { return V{o.measures.wall_force}; });
    add(
        "contacts (last frame)",
        [](const Outcome& o) { return std::to_string(o.measures.contacts); },
        [](const Outcome& o) { return V{static_cast<double>(o.measures.contacts)}; });
    add(
        "z* (last frame)", [](const Outcome& o) { return g(o.measures.coordination); },
        [](const Outcome& o) { return V{o.measures.coordination}; });
    add(
        "wall-clock time (s)", [](const Outcome& o) { return g(o.summary.wall_seconds); },
        [](const Outcome&) { return V{}; });
    add(
        "steps or events", [](const Outcome& o) { return std::to_string(o.summary.steps); },
        [](const Outcome&) { return V{}; });
    add(
        "solver iterations (sum)",
        [](const Outcome& o) {
            return o.measures.solver_iterations < 0 ? std::string("—")
                                                    : g(o.measures.solver_iterations);
        },
        [](const Outcome&) { return V{}; });
    return rows;
}

// Difference to the reference: relative |x − x_ref|/|x_ref| for scalars, ‖x − x_ref‖/‖x_ref‖
// for vectors; the absolute difference when the reference is 0.
std::string difference(const std::vector<double>& x, const std::vector<double>& ref) {
    if (x.empty() || x.size() != ref.size()) {
        return "—";
    }
    double dx = 0.0, r = 0.0;
    for (std::size_t k = 0; k < x.size(); ++k) {
        dx += (x[k] - ref[k]) * (x[k] - ref[k]);
        r += ref[k] * ref[k];
    }
    dx = std::sqrt(dx);
    r = std::sqrt(r);
    if (r > 1e-300) {
        return g(dx / r) + " rel.";
    }
    return g(dx) + " abs.";
}

bool run_plots(const CompareCommand& command, const std::filesystem::path& dir,
               const std::vector<const Outcome*>& ran, long grain, std::string& note) {
    std::vector<std::filesystem::path> files;
    for (const Outcome* o : ran) {
        files.push_back(o->file);
    }
    return draw_run_plots(command.python, dir, files, grain, note);
}

// The mean of a run's series over its steady part (core/time_statistics.hpp: the MSER-5 start
// checked by Geweke's diagnostic, else the second half) with its standard error by blocking;
// nullopt when the run has no such series.
std::optional<BlockedMean> steady_mean(const std::filesystem::path& file, const std::string& name) {
    const RunReader reader(file);
    const std::vector<std::string>& names = reader.series_names();
    if (std::find(names.begin(), names.end(), name) == names.end()) {
        return std::nullopt;
    }
    // Instants where the quantity has no value (NaN: no contact yet, no grain in the region)
    // are left out.
    std::vector<double> x = reader.read_series(name);
    std::erase_if(x, [](double v) { return !std::isfinite(v); });
    if (x.empty()) {
        return std::nullopt;
    }
    const SteadyState steady = steady_state(x);
    const std::size_t start = steady.found ? steady.start : x.size() / 2;
    return blocked_mean(std::span<const double>(x).subspan(start));
}

template <int D>
MeasuredRegime measure_regime(const Scene<D>& scene, const std::filesystem::path& run) {
    MeasuredRegime m;
    m.inertial_number = steady_mean(run, "inertial_number");
    m.pressure = steady_mean(run, "pressure");
    RegimeInputs inputs = regime_inputs<D>(scene);
    if (m.pressure && m.pressure->mean > 0.0 && inputs.law != StiffnessLaw::none) {
        inputs.pressure = m.pressure->mean;
        m.stiffness_number = classify_regime(inputs).stiffness_number.value;
        inputs.pressure = m.pressure->mean + m.pressure->standard_error;
        m.stiffness_error =
            std::abs(classify_regime(inputs).stiffness_number.value - m.stiffness_number);
    }
    return m;
}

// I and κ predicted from the scene (problems/cli/regime.hpp) beside those of each run.
template <int D>
void regime_table(const Scene<D>& scene, const std::vector<const Outcome*>& ran,
                  ReportDocument& doc) {
    const Regime predicted = classify_regime(regime_inputs<D>(scene));
    std::vector<std::string> header{"number", "predicted"};
    std::vector<std::string> i_row{
        "I", predicted.inertial_number.known() ? g(predicted.inertial_number.value) : "—"};
    std::vector<std::string> kappa_row{
        "κ", predicted.stiffness_number.known() ? g(predicted.stiffness_number.value) : "—"};
    for (const Outcome* o : ran) {
        header.push_back(o->method);
        const MeasuredRegime m = measure_regime<D>(scene, o->file);
        i_row.push_back(m.inertial_number ? g(m.inertial_number->mean) + " ± " +
                                                g(m.inertial_number->standard_error)
                                          : "— (no series inertial_number)");
        kappa_row.push_back(std::isfinite(m.stiffness_number)
                                ? g(m.stiffness_number) + " ± " + g(m.stiffness_error)
                            : m.pressure ? "—"
                                         : "— (no series pressure)");
    }
    // The measurements (docs/theory/measurements.md) side by side.
    std::vector<std::vector<std::string>> rows;
    for (const char* name : {"pressure", "normal_stress", "shear_stress", "effective_friction",
                             "solid_fraction", "coordination", "rattler_fraction", "mobilisation",
                             "inertial_number", "velocity_fluctuation"}) {
        std::vector<std::string> row{name};
        for (const Outcome* o : ran) {
            const std::optional<BlockedMean> m = steady_mean(o->file, name);
            row.push_back(m ? g(m->mean) + " ± " + g(m->standard_error) : "—");
        }
        rows.push_back(row);
    }
    std::vector<std::string> measured_header{"measurement"};
    for (const Outcome* o : ran) {
        measured_header.push_back(o->method);
    }
    doc.heading(2, "Measurements");
    doc.paragraph("Over the region of docs/theory/measurements.md at each output instant: the "
                  "mean over the steady part of each series (MSER-5 start checked by Geweke's "
                  "diagnostic, else the second half) ± its standard error by blocking; instants "
                  "without a value left out. `grains measure RUN.h5` gives every series.");
    doc.table(measured_header, rows);
    doc.heading(2, "Regime: predicted and measured");
    doc.paragraph("Predicted from the scene's imposed pressure and shear rate "
                  "(docs/theory/regimes.md); measured: the mean over the steady part of each "
                  "run's series, ± its standard error by blocking (κ from the mean pressure).");
    doc.table(header, {i_row, kappa_row});
}

// The force-chain picture of each run's last frame (problems/cli/picture_command.hpp).
void force_chain_pictures(const CompareCommand& command, const std::filesystem::path& dir,
                          const std::string& stem, const std::vector<const Outcome*>& ran,
                          ReportDocument& doc) {
    doc.heading(3, "Force chains, last frame");
    doc.paragraph("Segments between the centres of the grains in contact, width ∝ the normal "
                  "force (md: at the instant; cd: percussion / Δt; ed: impulses / the interval); "
                  "grains coloured by speed. `grains picture RUN.h5 --out FILE` redraws one.");
    for (const Outcome* o : ran) {
        PictureCommand picture;
        picture.run = o->file;
        picture.output = dir / (stem + "-" + o->method + "-forces.png");
        picture.python = command.python;
        std::string failure;
        try {
            failure = draw_picture(picture, checked_picture_frame(picture));
        } catch (const SceneError& e) {
            failure = e.what(); // a run that wrote no frame
        }
        if (failure.empty()) {
            doc.image(picture.output, o->method + ": force chains of the last frame");
        } else {
            doc.paragraph(o->method + ": no picture (" + failure + ").");
        }
    }
}

template <int D>
int compare(const Scene<D>& scene, const AnyScene& any, const CompareCommand& command,
            std::ostream& out) {
    std::filesystem::path dir = command.directory;
    if (dir.empty()) {
        dir = command.scene.stem().string() + "-compare";
    }
    std::filesystem::create_directories(dir);
    const std::string stem = command.scene.stem().string();

    std::vector<Outcome> outcomes;
    for (const std::string& name : command.methods) {
        const std::filesystem::path file = dir / (stem + "-" + name + ".h5");
        outcomes.push_back(run_one<D>(scene, name, file, command.quiet));
        const Outcome& o = outcomes.back();
        if (const int signal = o.ran ? o.summary.interrupted_by : 0; signal != 0) {
            // As `grains run` does (problems/cli/interrupt.hpp): the run's file keeps what it
            // reached, status "interrupted"; no further method is run and no report is written.
            out << "  " << name << ": interrupted at t = " << g(o.summary.simulated_time) << " -> "
                << file.string() << '\n';
            std::cerr << "grains: compare interrupted by "
                      << (signal == SIGINT ? "SIGINT" : "SIGTERM") << " during " << name << ": "
                      << file.string() << " keeps " << o.summary.frames
                      << " frames, status \"interrupted\"; no report written\n";
            return 128 + signal;
        }
        if (!o.ran) {
            out << "  " << name << ": cannot run: " << o.reason << '\n';
        } else {
            out << "  " << name << ": "
                << (o.summary.failed ? "FAILED: " + o.summary.failure : "completed") << " ("
                << g(o.summary.wall_seconds) << " s, " << o.summary.steps << " steps or events) -> "
                << file.string() << '\n';
        }
    }
    std::vector<const Outcome*> ran;
    for (const Outcome& o : outcomes) {
        if (o.ran) {
            ran.push_back(&o);
        }
    }

    ReportDocument doc;
    doc.heading(1, "grains compare: " + command.scene.filename().string());
    doc.paragraph("Scene " + command.scene.string() + ", " + std::to_string(D) + "D, " +
                  std::to_string(scene.grain_count()) + " grains, " +
                  std::to_string(scene.wall_count()) + " walls, duration " + g(scene.duration) +
                  ", output every " + g(scene.output_interval) +
                  " (the same output instants for every method)." +
                  (command.overrides.empty() ? "" : " Overrides: " + [&] {
                      std::string s;
                      for (const std::string& o : command.overrides) {
                          s += (s.empty() ? "" : ", ") + o;
                      }
                      return s;
                  }()));
    doc.heading(2, "Derived numbers");
    std::vector<std::vector<std::string>> number_rows;
    for (const DerivedNumber& d : derived_numbers(any)) {
        number_rows.push_back({d.name, d.value, d.definition});
    }
    doc.table({"number", "value", "definition"}, number_rows);
    std::ostringstream check;
    print_check_report(any, check);
    doc.preformatted(check.str());

    doc.heading(2, "Methods");
    std::vector<std::vector<std::string>> method_rows;
    for (const Outcome& o : outcomes) {
        std::string what = !o.ran             ? "cannot run: " + o.reason
                           : o.summary.failed ? "failed: " + o.summary.failure
                                              : "completed";
        method_rows.push_back(
            {o.method, method_summary(o.method), what, o.ran ? o.file.filename().string() : "—"});
    }
    doc.table({"method", "what it is", "outcome", "run file"}, method_rows);

    int code = 2;
    for (const Outcome* o : ran) {
        if (!o->summary.failed) {
            code = 0;
        }
    }
    if (ran.empty()) {
        doc.paragraph("No method could run this scene.");
    } else {
        std::size_t reference = 0;
        if (!command.reference.empty()) {
            const auto it = std::find_if(ran.begin(), ran.end(), [&](const Outcome* o) {
                return o->method == command.reference;
            });
            if (it == ran.end()) {
                throw SceneError("grains compare: the reference method '" + command.reference +
                                 "' did not run");
            }
            reference = static_cast<std::size_t>(it - ran.begin());
        }
        const std::vector<Row> rows = observables(ran);
        std::vector<std::string> header{"observable"};
        for (const Outcome* o : ran) {
            header.push_back(o->method);
        }
        std::vector<std::vector<std::string>> table;
        for (const Row& r : rows) {
            std::vector<std::string> line{r.name};
            line.insert(line.end(), r.text.begin(), r.text.end());
            table.push_back(line);
        }
        doc.heading(2, "Observables");
        doc.table(header, table);
        regime_table<D>(scene, ran, doc);

        doc.heading(2, "Differences to " + ran[reference]->method);
        doc.paragraph("‖x − x_ref‖/‖x_ref‖ (rel.), or ‖x − x_ref‖ when the reference is 0 (abs.).");
        std::vector<std::vector<std::string>> diffs;
        for (const Row& r : rows) {
            if (r.values[reference].empty()) {
                continue;
            }
            std::vector<std::string> line{r.name};
            for (std::size_t k = 0; k < ran.size(); ++k) {
                line.push_back(k == reference ? "reference"
                                              : difference(r.values[k], r.values[reference]));
            }
            diffs.push_back(line);
        }
        doc.table(header, diffs);

        doc.heading(2, "Plots");
        const long grain = command.grain >= 0 ? command.grain : fastest_grain(scene);
        if (grain >= static_cast<long>(scene.grain_count())) {
            throw SceneError("grains compare: --grain " + std::to_string(grain) +
                             " is not a grain of the scene");
        }
        std::string note;
        std::error_code absent;
        std::filesystem::remove(dir / "profiles.png", absent); // drawn anew, or not at all
        if (!command.plots) {
            doc.paragraph("Plots not requested (--no-plots).");
        } else if (run_plots(command, dir, ran, grain, note)) {
            doc.paragraph("Drawn by plot_runs.py (beside this report) from the run files: "
                          "/usr/bin/python3 plot_runs.py RUN.h5 … --grain K redraws them.");
            doc.image(dir / "kinetic_energy.png", "kinetic energy against time");
            doc.image(dir / "grain_velocity.png",
                      "velocity of grain " + std::to_string(grain) + " at each frame");
            doc.image(dir / "contact_force.png", "Σ|F| over the contacts of each frame");
            if (std::filesystem::exists(dir / "profiles.png")) {
                doc.image(dir / "profiles.png",
                          "profiles across the gradient axis, averaged over the second half of "
                          "the run");
            }
            force_chain_pictures(command, dir, stem, ran, doc);
        } else {
            doc.paragraph(note);
        }
    }

    {
        std::ofstream md(dir / "report.md");
        md << doc.markdown();
        std::ofstream html(dir / "report.html");
        html << doc.html("grains compare: " + command.scene.filename().string());
        if (!md || !html) {
            throw std::runtime_error("grains compare: cannot write the report in " + dir.string());
        }
    }
    out << "report: " << (dir / "report.md").string() << " and " << (dir / "report.html").string()
        << '\n';
    return code;
}

} // namespace

MeasuredRegime measured_regime(const AnyScene& scene, const std::filesystem::path& run) {
    return std::visit([&](const auto& s) { return measure_regime(s, run); }, scene);
}

std::vector<DerivedNumber> derived_numbers(const AnyScene& scene) {
    return std::visit([](const auto& s) { return numbers(s); }, scene);
}

bool draw_run_plots(const std::string& python, const std::filesystem::path& dir,
                    const std::vector<std::filesystem::path>& runs, long grain, std::string& note) {
    const std::filesystem::path script = dir / "plot_runs.py";
    {
        std::ofstream s(script);
        s << plot_script::plot_runs;
    }
    std::string line = python + " '" + script.string() + "' --out '" + dir.string() + "' --grain " +
                       std::to_string(grain);
    for (const std::filesystem::path& run : runs) {
        line += " '" + run.string() + "'";
    }
    const std::filesystem::path log = dir / "plot_runs.log";
    line += " >'" + log.string() + "' 2>&1";
    const int status = std::system(line.c_str());
    if (status != 0) {
        note = "The plots could not be made (" + python +
               " with h5py and matplotlib is needed; see " + log.filename().string() + ").";
        return false;
    }
    return true;
}

int compare_command(const CompareCommand& command, std::ostream& out) {
    const AnyScene any = read_scene_file(command.scene, command.overrides);
    const std::vector<std::string> known = method_names();
    for (const std::string& m : command.methods) {
        if (std::find(known.begin(), known.end(), m) == known.end()) {
            std::string list;
            for (const std::string& k : known) {
                list += (list.empty() ? "" : ", ") + k;
            }
            throw SceneError("grains compare: unknown method '" + m + "' (available: " + list +
                             ")");
        }
    }
    out << "grains compare: " << command.scene.string() << '\n';
    return std::visit([&](const auto& scene) { return compare(scene, any, command, out); }, any);
}

} // namespace grains
