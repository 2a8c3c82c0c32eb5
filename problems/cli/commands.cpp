#include "problems/cli/commands.hpp"

#include "core/errors.hpp"
#include "core/observables.hpp"
#include "core/run_loop.hpp"
#include "core/scene_reader.hpp"
#include "problems/cli/check_report.hpp"
#include "problems/cli/interrupt.hpp"
#include "problems/cli/progress_line.hpp"
#include "problems/cli/report_text.hpp"
#include "problems/compare/compare.hpp"
#include "problems/scenes/builtin_scenes.hpp"
#include "solvers/registry.hpp"

#include <csignal>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <variant>

namespace grains {

namespace {

std::string g(double x) {
    return report_text::number(x);
}

void row(std::ostream& out, const std::string& name, const std::string& value) {
    report_text::row(out, name, value, 18);
}

std::filesystem::path xdmf_of(const std::filesystem::path& h5) {
    std::filesystem::path x = h5;
    return x.replace_extension(".xdmf");
}

template <int D>
void print_summary(const Scene<D>& scene, const Method<D>& method, const RunResult<D>& result,
                   const std::filesystem::path& output, std::ostream& out) {
    const RunSummary& s = result.summary;
    row(out, "method", s.method);
    row(out, "grains", std::to_string(s.grains) + " (" + std::to_string(D) + "D)");
    row(out, "simulated time",
        g(s.simulated_time) + " of " + g(scene.duration) + " (" + std::to_string(s.frames) +
            " frames, " + std::to_string(s.steps) + " steps)");
    row(out, "wall time", g(s.wall_seconds) + " s");
    row(out, "kinetic energy",
        g(s.last("kinetic_energy")) + " (initial " + g(kinetic_energy(scene, scene.initial)) + ")");
    for (const std::string& ignored : method.ignored_inputs()) {
        row(out, "ignores", ignored);
    }
    if (!output.empty()) {
        row(out, "output", output.string() + " (ParaView: " + xdmf_of(output).string() + ")");
    }
    if (s.failed) {
        row(out, "FAILED", s.failure);
    }
}

template <int D>
int run_scene(const Scene<D>& scene, const std::string& method_name,
              const std::filesystem::path& output, bool quiet, std::ostream& out,
              RunResult<D>* keep = nullptr) {
    std::unique_ptr<Method<D>> method = make_method<D>(method_name, scene);
    ProgressLine progress(method->name(), scene.duration, !quiet);
    RunOptions options;
    options.output = output;
    options.progress = [&progress](double t) { progress.update(t); };
    options.stop = &install_interrupt_handlers();
    set_stage_methods(options, method_name);
    RunResult<D> result = run<D>(scene, *method, options);
    progress.finish();
    print_summary<D>(scene, *method, result, output, out);
    for (const std::string& warning : result.summary.warnings) {
        std::cerr << "grains: warning: " << warning << '\n';
    }
    if (result.summary.failed) {
        std::cerr << "grains: run failed: " << result.summary.failure << '\n';
    }
    int code = result.summary.failed ? 2 : 0;
    if (const int signal = result.summary.interrupted_by; signal != 0 && !result.summary.failed) {
        std::cerr << "grains: interrupted by " << (signal == SIGINT ? "SIGINT" : "SIGTERM")
                  << " at t = " << g(result.summary.simulated_time)
                  << (output.empty() ? std::string()
                                     : ": " + output.string() + " keeps " +
                                           std::to_string(result.summary.frames) +
                                           " frames, status \"interrupted\"")
                  << '\n';
        code = 128 + signal; // the shell's convention for a process ended by a signal
    }
    if (keep != nullptr) {
        *keep = std::move(result);
    }
    return code;
}

} // namespace

int run_command(const RunCommand& command, std::ostream& out) {
    const AnyScene any = read_scene_file(command.scene, command.overrides);
    std::filesystem::path output = command.output;
    if (output.empty()) {
        output = command.scene.stem().string() + "-" + command.method + ".h5";
    }
    return std::visit(
        [&](const auto& scene) {
            return run_scene(scene, command.method, output, command.quiet, out);
        },
        any);
}

int check_command(const std::filesystem::path& scene, const std::vector<std::string>& overrides,
                  std::ostream& out) {
    print_check_report(read_scene_file(scene, overrides), out);
    return 0;
}

int demo_command(const DemoCommand& command, std::ostream& out) {
    const AnyScene any = read_scene_text(builtin_scenes::two_grains, "built-in two_grains.toml");
    const Scene<2>& scene = std::get<Scene<2>>(any);
    out << "grains demo: the built-in two-grain collision (problems/scenes/two_grains.toml)\n"
        << "  two equal disks at ±1 along x, e_N = " << g(scene.law.restitution)
        << ", touching at t = 0.25\n\n";
    std::filesystem::create_directories(command.directory);
    int code = 0;
    struct Final {
        std::string method;
        Vec<2> v0, v1;
    };
    std::vector<Final> finals;
    for (const std::string& name : method_names()) {
        RunResult<2> result;
        const std::filesystem::path output = command.directory / ("demo-" + name + ".h5");
        code = std::max(code, run_scene<2>(scene, name, output, command.quiet, out, &result));
        finals.push_back({name, result.state.velocity[0], result.state.velocity[1]});
        out << '\n';
    }
    out << "final velocities along x (a rigid collision with e_N = " << g(scene.law.restitution)
        << " gives ∓" << g(scene.law.restitution) << ")\n";
    for (const Final& f : finals) {
        row(out, f.method, "grain 0: " + g(f.v0.x()) + "   grain 1: " + g(f.v1.x()));
    }
    if (!command.plane_shear) {
        return code;
    }
    // What the framework is for: one dense flow, several methods, the same measurements.
    out << "\ngrains demo: a small plane shear between rough walls "
           "(problems/scenes/plane_shear_demo.toml), compared by md, cd and ed\n";
    const std::filesystem::path scene_file = command.directory / "plane_shear_demo.toml";
    {
        std::ofstream file(scene_file);
        file << builtin_scenes::plane_shear_demo;
        if (!file) {
            throw std::runtime_error("cannot write " + scene_file.string());
        }
    }
    CompareCommand compare;
    compare.scene = scene_file;
    compare.directory = command.directory / "plane-shear";
    compare.quiet = command.quiet;
    const int compared = compare_command(compare, out);
    out << "  the report: steady-state pressure, μ*, Φ, z, I and δv of each method side by side "
           "with error bars,\n  the profiles across the gap and each run's force chains: "
        << (compare.directory / "report.html").string() << '\n';
    return std::max(code, compared);
}

} // namespace grains
