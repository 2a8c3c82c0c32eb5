#include "problems/cli/check_report.hpp"

#include "problems/cli/regime.hpp"
#include "problems/cli/report_text.hpp"

#include "core/errors.hpp"
#include "core/initial_overlaps.hpp"
#include "core/scene_limits.hpp"
#include "laws/hertz_impact.hpp"
#include "laws/linear_dashpot.hpp"
#include "solvers/md/md_model.hpp"
#include "solvers/registry.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <string>
#include <vector>

namespace grains {

namespace {

std::string g(double x) {
    return report_text::number(x);
}

void row(std::ostream& out, const std::string& name, const std::string& value) {
    report_text::row(out, name, value, 24);
}

template <int D>
std::string vec(const Vec<D>& v) {
    std::string s = "(";
    for (int a = 0; a < D; ++a) {
        s += (a ? ", " : "") + g(v[a]);
    }
    return s + ")";
}

struct PairKind {
    std::string name;
    double reduced_mass;
    double reduced_radius; // ∞ for a wall partner is represented by the grain's own radius
};

template <int D>
std::vector<PairKind> pair_kinds(const Scene<D>& scene) {
    const auto& m = scene.grains.mass;
    const auto& d = scene.grains.diameter;
    const auto light = std::min_element(m.begin(), m.end()) - m.begin();
    const auto heavy = std::max_element(m.begin(), m.end()) - m.begin();
    std::vector<PairKind> kinds;
    if (scene.grain_count() >= 2) {
        kinds.push_back({"lightest pair", m[light] / 2, d[light] / 4});
        if (heavy != light && m[heavy] != m[light]) {
            kinds.push_back({"heaviest pair", m[heavy] / 2, d[heavy] / 4});
        }
    }
    if (!scene.walls.empty()) {
        kinds.push_back({"lightest on a wall", m[light], d[light] / 2});
    }
    return kinds;
}

template <int D>
int report(const Scene<D>& scene, std::ostream& out) {
    std::vector<std::string> warnings;
    const std::size_t n = scene.grain_count();

    out << "scene " << scene.source_name << '\n';
    row(out, "dimension", std::to_string(D) + (D == 2 ? " (disks)" : " (spheres)"));
    row(out, "grains", std::to_string(n));
    if (n > 0) {
        const auto& m = scene.grains.mass;
        const auto& d = scene.grains.diameter;
        double total = 0.0;
        for (double x : m) {
            total += x;
        }
        row(out, "total mass", g(total));
        row(out, "grain mass",
            "[" + g(*std::min_element(m.begin(), m.end())) + ", " +
                g(*std::max_element(m.begin(), m.end())) + "]");
        row(out, "diameter",
            "[" + g(*std::min_element(d.begin(), d.end())) + ", " +
                g(*std::max_element(d.begin(), d.end())) + "]");
    } else {
        warnings.push_back("the scene has no grains");
    }
    for (std::size_t k = 0; k < scene.generated.size(); ++k) {
        const GeneratedGrains& made = scene.generated[k];
        std::string what = made.kind + ": " + std::to_string(made.count) + " grains";
        if (made.count > 0) {
            what += " (" + std::to_string(made.first) + "–" +
                    std::to_string(made.first + made.count - 1) + ")";
        }
        if (std::isfinite(made.solid_fraction)) {
            what += ", solid fraction " + g(made.solid_fraction) + " of its region";
        }
        if (made.body >= 0) {
            what += ", body " + std::to_string(made.body);
        }
        row(out, "generate " + std::to_string(k), what);
    }
    row(out, "walls", std::to_string(scene.wall_count()));
    if (scene.box.defined) {
        std::string box;
        for (int a = 0; a < D; ++a) {
            box += (a ? " × [" : "[") + g(scene.box.lower[a]) + ", " + g(scene.box.upper[a]) + "]" +
                   (scene.box.periodic[a] ? " periodic" : "");
        }
        row(out, "box", box);
    }
    row(out, "gravity", vec<D>(scene.gravity));
    const double frames = output_instant_count(scene.duration, scene.output_interval);
    row(out, "duration",
        g(scene.duration) + ", output every " + g(scene.output_interval) + " (" + g(frames) +
            " frames)");
    for (std::size_t k = 1; k <= scene.stages.size(); ++k) {
        const SceneStage<D>& stage = scene.stages[k - 1];
        std::string set;
        for (const std::string& o : stage.set) {
            set += (set.empty() ? "" : ", ") + o;
        }
        row(out, "stage " + std::to_string(k), "from t = " + g(stage.start) + ": " + set);
    }
    if (frames > 1e5) {
        warnings.push_back("more than 100000 output frames: the output file will be large");
    }

    // Contact law and its derived numbers (PHYSICS.md §1).
    const LawParameters& law = scene.law;
    out << "law\n";
    row(out, "friction μ", g(law.friction));
    row(out, "restitution e_N", g(law.restitution));
    row(out, "tangential e_T", g(law.tangential_restitution));
    const std::vector<PairKind> kinds = n > 0 ? pair_kinds(scene) : std::vector<PairKind>{};
    if (law.normal == NormalLaw::linear) {
        row(out, "normal", "linear spring–dashpot");
        if (!law.has_kn()) {
            row(out, "kn", "not set (only rigid methods can run this scene)");
        } else {
            row(out, "kn", g(law.kn));
            row(out, "kt", g(law.tangential_stiffness()) + (law.kt < 0 ? " (kn/2)" : ""));
            const double zeta = linear_dashpot::damping_ratio(law.restitution);
            row(out, "ζ = α_N/α_c", g(zeta) + "   (−ln e_N / √(π² + ln² e_N))");
            for (const PairKind& k : kinds) {
                const double alpha_c = linear_dashpot::critical_damping(k.reduced_mass, law.kn);
                const double tau =
                    linear_dashpot::collision_duration(k.reduced_mass, law.kn, zeta * alpha_c);
                out << "  " << k.name << " (m* = " << g(k.reduced_mass) << ")\n";
                row(out, "  α_c = 2√(m* kn)", g(alpha_c));
                row(out, "  α_N = ζ α_c", g(zeta * alpha_c));
                row(out, "  τ_c", g(tau) + "   (π [kn/m* − (α_N/2m*)²]^(−1/2))");
            }
            if (law.restitution == 0.0) {
                warnings.push_back("restitution = 0 makes the linear dashpot critical (ζ = 1): "
                                   "contacts do not end by h = 0");
            }
        }
    } else {
        row(out, "normal", "Hertz–Mindlin");
        row(out, "E", g(law.youngs_modulus));
        row(out, "ν", g(law.poisson_ratio));
        double v_max = 0.0;
        for (const auto& v : scene.initial.velocity) {
            v_max = std::max(v_max, v.norm());
        }
        const double e_grain = hertz_impact::effective_modulus(
            law.youngs_modulus, law.poisson_ratio, law.youngs_modulus, law.poisson_ratio);
        row(out, "E* (grain pair)", g(e_grain) + "   (E / (2(1 − ν²)))");
        if (v_max > 0.0) {
            for (const PairKind& k : kinds) {
                // A wall in this scene is rigid: 1/E* = (1 − ν²)/E.
                const bool wall = k.name.find("wall") != std::string::npos;
                const double e_star = wall ? hertz_impact::effective_modulus_on_rigid(
                                                 law.youngs_modulus, law.poisson_ratio)
                                           : e_grain;
                const double v = wall ? v_max : 2 * v_max;
                row(out, "τ_c " + k.name,
                    g(hertz_impact::duration(k.reduced_mass, k.reduced_radius, e_star, v)) +
                        "   (Hertz, at the largest initial approach speed " + g(v) + ")");
            }
        }
        if (D == 2) {
            warnings.push_back("the Hertz law is a law of spheres; in 2D it is used as given");
        }
    }

    out << "time steps\n";
    for (const std::string& name : method_names()) {
        row(out, name, describe_timestep<D>(name, scene));
    }
    // A run of 10⁸ steps or more is hours to years: a tiny density or a huge stiffness gives
    // such a step with every key in range, and the run would look like a hang.
    std::vector<std::pair<std::string, double>> steps;
    try {
        steps.emplace_back("md", scene.duration / make_md_model<D>(scene).timestep);
    } catch (const SceneError&) {
        // md cannot run the scene: the time-step line says why
    }
    if (scene.cd.timestep > 0.0) {
        steps.emplace_back("cd", scene.duration / scene.cd.timestep);
    }
    for (const auto& [name, count] : steps) {
        if (count > steps_warning) {
            warnings.push_back(name + " would take " + g(count) +
                               " steps (duration / timestep): above " + g(steps_warning) +
                               ", the run may not finish");
        }
    }
    // ed has no step, but its events follow the grains' own time scale: the time a grain takes
    // to cross its diameter at the largest speed, or to fall by it under gravity. A duration of
    // 10⁸ such times is at least as many events (gravity = 1e308: the clock stays at 0).
    if (n > 0) {
        const auto& d = scene.grains.diameter;
        const double d_min = *std::min_element(d.begin(), d.end());
        double v_max = 0.0;
        for (const auto& v : scene.initial.velocity) {
            v_max = std::max(v_max, v.stableNorm());
        }
        for (const auto& w : scene.walls) {
            v_max = std::max(v_max, w.velocity.stableNorm());
        }
        double scale = v_max > 0.0 ? d_min / v_max : std::numeric_limits<double>::infinity();
        // stableNorm: the squares of a gravity of 1e308 overflow.
        const double g_norm = scene.gravity.stableNorm();
        if (g_norm > 0.0) {
            scale = std::min(scale, std::sqrt(d_min / g_norm));
        }
        if (scene.duration / scale > steps_warning) {
            warnings.push_back("ed: the duration is " + g(scene.duration / scale) +
                               " times the time a grain takes to cross its diameter (" + g(scale) +
                               "): above " + g(steps_warning) + ", the run may not finish");
        }
    }

    out << "ignored inputs\n";
    for (const std::string& name : method_names()) {
        try {
            for (const std::string& ignored : make_method<D>(name, scene)->ignored_inputs()) {
                row(out, name, ignored);
            }
        } catch (const SceneError&) {
            // the method cannot run the scene: the time-step line says why
        }
    }

    if (n > 0) {
        const InitialOverlaps overlaps = find_initial_overlaps<D>(scene);
        if (overlaps.count > 0) {
            warnings.push_back(describe_overlaps<D>(scene, overlaps) +
                               " — rigid methods refuse this scene; md needs "
                               "[md] allow_initial_overlap = true");
        }
    }

    if (n > 0) {
        print_regime(classify_regime(regime_inputs<D>(scene)), out);
    }

    out << "warnings (" << warnings.size() << ")\n";
    for (const std::string& w : warnings) {
        out << "  " << w << '\n';
    }
    return static_cast<int>(warnings.size());
}

} // namespace

int print_check_report(const AnyScene& scene, std::ostream& out) {
    return std::visit([&](const auto& s) { return report(s, out); }, scene);
}

} // namespace grains
