#include "core/errors.hpp"
#include "core/run_reader.hpp"
#include "problems/validation/cross_cases.hpp"
#include "solvers/registry.hpp"

namespace grains {

std::vector<ValidationCase> cross_cases() {
    const std::string readme = "validation/cross/README.md";
    return {
        {"cross/binary-collision",
         "binary collisions: md converges to cd and ed (exact) as k_n grows", readme + " §1",
         cross_binary_collision},
        {"cross/cooling-gas", "cooling of a dilute inelastic gas: ed and stiff md agree on T(t)",
         readme + " §2", cross_cooling_gas},
        {"cross/settled-pile",
         "a pile settled under gravity: stiff md and cd agree on Φ, z*, wall "
         "loads",
         readme + " §3", cross_settled_pile},
        {"cross/incline", "a grain on an incline: md and cd against the analytic accelerations",
         readme + " §4", cross_incline},
        {"cross/newton-cradle", "Newton's cradle: how each method distributes the impulse",
         readme + " §5", cross_newton_cradle},
    };
}

namespace cross_case {

template <int D>
Scene<D> load(const ValidationContext& context, const std::string& file,
              const std::vector<std::string>& overrides) {
    AnyScene any = read_scene_file(context.source_dir / "validation/cross" / file, overrides);
    if (dimension_of(any) != D) {
        throw SceneError("validation/cross/" + file + " is not a " + std::to_string(D) + "D scene");
    }
    return std::get<Scene<D>>(std::move(any));
}

template <int D>
MethodRun<D> run(const Scene<D>& scene, const std::string& method, const ValidationContext& context,
                 const std::string& tag) {
    std::filesystem::create_directories(context.scratch_dir);
    MethodRun<D> r;
    r.file = context.scratch_dir / (tag + "-" + method + ".h5");
    std::unique_ptr<Method<D>> m = make_method<D>(method, scene);
    RunOptions options;
    options.output = r.file;
    RunResult<D> result = grains::run<D>(scene, *m, options);
    r.summary = std::move(result.summary);
    r.state = std::move(result.state);
    if (r.summary.failed) {
        throw RunFailure(method + " on " + tag + ": " + r.summary.failure);
    }
    return r;
}

std::vector<double> series(const std::filesystem::path& file, const std::string& name) {
    const RunReader reader(file);
    return reader.read_series(name);
}

double slope(const std::vector<double>& x, const std::vector<double>& y, double x0, double x1) {
    double n = 0.0, sx = 0.0, sy = 0.0;
    for (std::size_t k = 0; k < x.size(); ++k) {
        if (x[k] >= x0 && x[k] <= x1) {
            n += 1.0;
            sx += x[k];
            sy += y[k];
        }
    }
    const double xm = sx / n, ym = sy / n;
    double sxx = 0.0, sxy = 0.0;
    for (std::size_t k = 0; k < x.size(); ++k) {
        if (x[k] >= x0 && x[k] <= x1) {
            sxx += (x[k] - xm) * (x[k] - xm);
            sxy += (x[k] - xm) * (y[k] - ym);
        }
    }
    return sxy / sxx;
}

template Scene<2> load<2>(const ValidationContext&, const std::string&,
                          const std::vector<std::string>&);
template Scene<3> load<3>(const ValidationContext&, const std::string&,
                          const std::vector<std::string>&);
template MethodRun<2> run<2>(const Scene<2>&, const std::string&, const ValidationContext&,
                             const std::string&);
template MethodRun<3> run<3>(const Scene<3>&, const std::string&, const ValidationContext&,
                             const std::string&);

} // namespace cross_case

} // namespace grains
