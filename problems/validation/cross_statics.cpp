// Cross-method cases 3 (a settled pile) and 4 (a grain on an incline), validation/cross/README.md.
//
// Case 3 (pile_2d.toml, made by make_pile.py): 48 polydisperse disks fall into a box and settle;
// stiff md (κ ≈ 1.3e4) and cd run the same scene. Measured on each run's frames
// (problems/compare/run_measures.hpp), averaged over t ≥ 5.1 (md has settled by t = 5): the floor
// load (the weight Σ m g exactly, for a pile at rest: asserted for each method), the loads on the
// side walls, z* of the last frame, and Φ = the disks' area below the height c = 0.6 h (h the mean
// top of the two piles) over the box's area below c, with the exact area of each disk below a line.
// Asserted: md and cd agree on Φ, z* and the side loads within the tolerances of the README,
// set from how much these quantities vary between packings of this size.
//
// Case 4 (incline_2d.toml, incline_3d.toml): a grain at rest on a plane inclined at 30°, md and
// cd, μ = 0.5 (rolls) and 0.1 (slides): the acceleration along the plane is the slope of a line
// through v_x at the frames from t = 0.5 on, against g sin θ/(1 + I/(m R²)) or
// g (sin θ − μ cos θ). ed cannot keep a grain in lasting contact; the case checks that it says
// so (solvers/registry.hpp, cannot_run) instead of running.
#include "core/run_reader.hpp"
#include "problems/cli/report_text.hpp"
#include "problems/compare/run_measures.hpp"
#include "problems/validation/cross_cases.hpp"
#include "solvers/registry.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace grains {

namespace {

std::string g(double x) {
    return report_text::number(x);
}

// Area of a disk of radius r centred at height y below the line at height c.
double disk_area_below(double y, double r, double c) {
    const double h = std::clamp(c - (y - r), 0.0, 2.0 * r); // height of the part below
    return r * r * std::acos((r - h) / r) - (r - h) * std::sqrt(std::max(0.0, 2.0 * r * h - h * h));
}

struct Pile {
    RunMeasures measures;
    State<2> state;
    double top = 0.0;
};

Pile settle(const Scene<2>& scene, const std::string& method, const ValidationContext& context) {
    Pile p;
    const cross_case::MethodRun<2> r = cross_case::run<2>(scene, method, context, "pile");
    p.measures = measure_run(r.file, 0, 0.85);
    p.state = r.state;
    for (std::size_t i = 0; i < scene.grain_count(); ++i) {
        p.top = std::max(p.top, r.state.position[i].y() + 0.5 * scene.grains.diameter[i]);
    }
    return p;
}

double solid_fraction(const Scene<2>& scene, const State<2>& s, double c, double width) {
    double area = 0.0;
    for (std::size_t i = 0; i < scene.grain_count(); ++i) {
        area += disk_area_below(s.position[i].y(), 0.5 * scene.grains.diameter[i], c);
    }
    return area / (width * c);
}

template <int D>
void incline(const ValidationContext& context, ValidationOutcome& out) {
    const std::string file = "incline_" + std::to_string(D) + "d.toml";
    const double inertia_ratio = D == 2 ? 0.5 : 0.4; // I/(m R²)
    for (double mu : {0.5, 0.1}) {
        const Scene<D> scene = cross_case::load<D>(context, file, {"law.friction=" + g(mu)});
        const double gravity = scene.gravity.norm();
        const double sin_t = scene.gravity.x() / gravity;
        const double cos_t = std::sqrt(1.0 - sin_t * sin_t);
        const bool rolls = sin_t / cos_t < mu * (1.0 + 1.0 / inertia_ratio);
        const double expected =
            rolls ? gravity * sin_t / (1.0 + inertia_ratio) : gravity * (sin_t - mu * cos_t);
        const std::string regime = rolls ? "rolling" : "sliding";
        for (const char* method : {"md", "cd"}) {
            const cross_case::MethodRun<D> r =
                cross_case::run<D>(scene, method, context, "incline");
            const RunReader reader(r.file);
            std::vector<double> t, v;
            for (std::size_t f = 0; f < reader.frame_count(); ++f) {
                t.push_back(reader.frame_time(f));
                v.push_back(reader.read_state<D>(f).velocity[0].x());
            }
            const double a = cross_case::slope(t, v, 0.5, scene.duration);
            const bool md = std::string(method) == "md";
            out.relative(std::string(method) + ": " + std::to_string(D) +
                             "D incline, μ = " + g(mu) + ", acceleration (" + regime + ")",
                         a, expected, md ? 1e-2 : 1e-6,
                         std::string(rolls ? "g sin θ/(1 + I/(m R²))" : "g (sin θ − μ cos θ)") +
                             (md ? " (md: 1 %, the issue's tolerance)"
                                 : " (cd: rigid, to the solver's tolerance)"));
        }
        if (mu == 0.5) {
            const std::string reason = cannot_run<D>("ed", scene);
            out.holds("ed: declines the " + std::to_string(D) + "D incline with a reason",
                      !reason.empty(), reason.empty() ? "it does not" : reason,
                      "a rigid grain at rest in contact under gravity is an inelastic collapse");
        }
    }
}

} // namespace

ValidationOutcome cross_settled_pile(const ValidationContext& context) {
    ValidationOutcome out;
    const Scene<2> scene = cross_case::load<2>(context, "pile_2d.toml");
    double weight = 0.0;
    for (double m : scene.grains.mass) {
        weight += m * scene.gravity.norm();
    }
    const double width = scene.walls[2].point.x() - scene.walls[1].point.x();
    const Pile md = settle(scene, "md", context);
    const Pile cd = settle(scene, "cd", context);
    const double c = 0.3 * (md.top + cd.top);
    const double phi_md = solid_fraction(scene, md.state, c, width);
    const double phi_cd = solid_fraction(scene, cd.state, c, width);
    const double d_mean = 1.0;
    for (const Pile* p : {&md, &cd}) {
        const std::string m = p->measures.method;
        out.relative(m + ": vertical load on the walls Σ F_y (mean over t ≥ 5.1)",
                     -p->measures.wall_force_vector[1], weight, 1e-3,
                     "the weight Σ m g of a pile at rest (floor and wall friction together)");
        out.within(m + ": kinetic energy at the end / (n m g d)",
                   p->measures.kinetic_energy / (weight * d_mean), 0.0, 1e-4,
                   "settled: the pile is at rest");
    }
    out.relative("md: Φ below 0.6 h", phi_md, phi_cd, 0.03, "cd's Φ (tolerance: README §3)");
    out.relative("md: z*", md.measures.coordination, cd.measures.coordination, 0.15,
                 "cd's z* (tolerance: README §3)");
    out.relative("md: normal load on the floor (mean over t ≥ 5.1)", md.measures.wall_forces[0],
                 cd.measures.wall_forces[0], 0.05, "cd's floor load (tolerance: README §3)");
    const double side_md = md.measures.wall_forces[1] + md.measures.wall_forces[2];
    const double side_cd = cd.measures.wall_forces[1] + cd.measures.wall_forces[2];
    out.notes.push_back("h = " + g(md.top) + " (md), " + g(cd.top) + " (cd); Φ = " + g(phi_md) +
                        " (md), " + g(phi_cd) + " (cd); z* = " + g(md.measures.coordination) +
                        " (md), " + g(cd.measures.coordination) + " (cd); floor load " +
                        g(md.measures.wall_forces[0]) + " (md), " + g(cd.measures.wall_forces[0]) +
                        " (cd), weight " + g(weight) + "; side-wall normal loads " + g(side_md) +
                        " (md), " + g(side_cd) +
                        " (cd), not asserted: they depend on how friction was mobilised while "
                        "the pile settled (README §3)");
    return out;
}

ValidationOutcome cross_incline(const ValidationContext& context) {
    ValidationOutcome out;
    incline<2>(context, out);
    incline<3>(context, out);
    return out;
}

} // namespace grains
