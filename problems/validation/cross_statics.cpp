// Cross-method cases 3 (a settled pile) and 4 (a grain on an incline), validation/cross/README.md.
//
// Case 3 (pile_2d.toml, made by make_pile.py): 48 polydisperse disks fall into a box and settle;
// stiff md (κ ≈ 1.3e4) and cd run the same scene, from several initial states (packings: the
// file's, and the same grains with their initial velocities drawn anew). Measured on each run's
// frames (problems/compare/run_measures.hpp), averaged over t ≥ 5.1 (md has settled by t = 5):
// the vertical load on the walls (the weight Σ m g exactly, for a pile at rest: asserted for each
// run), the floor's and side walls' normal loads, z* of the last frame, and Φ = the disks' area
// below the height c = 0.6 h (h the mean top of the two piles) over the box's area below c, with
// the exact area of each disk below a line. One packing of 48 disks is a chaotic sample: the
// methods are compared on the means over the packings, paired by initial state, against the
// standard error of the mean difference (README §3 gives the spreads measured).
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
#include <cstdint>
#include <numbers>

namespace grains {

namespace {

std::string g(double x) {
    return report_text::number(x);
}

// The two-sided 99 % quantile of Student's t with `dof` degrees of freedom (dof ≥ 1; the value
// for 20 above 20, which errs on the wide side).
double student_t_99(std::size_t dof) {
    static constexpr double quantile[20] = {63.657, 9.925, 5.841, 4.604, 4.032, 3.707, 3.499,
                                            3.355,  3.250, 3.169, 3.106, 3.055, 3.012, 2.977,
                                            2.947,  2.921, 2.898, 2.878, 2.861, 2.845};
    return quantile[std::min<std::size_t>(dof, 20) - 1];
}

struct Pile {
    RunMeasures measures;
    State<2> state;
    double top = 0.0;
    double window_kinetic = 0.0; // largest kinetic energy over the averaging window
};

// The averaging window: the last 15 % of the run (t ≥ 6.8 of 8).
constexpr double pile_window = 0.85;
// At rest over the window: kinetic energy below 10⁻⁶ n m g d throughout (the settled piles
// measured reach 10⁻¹⁰ to 10⁻⁷).
constexpr double pile_rest = 1e-6;

Pile settle(const Scene<2>& scene, const std::string& method, const ValidationContext& context,
            const std::string& tag) {
    Pile p;
    const cross_case::MethodRun<2> r = cross_case::run<2>(scene, method, context, tag);
    p.measures = measure_run(r.file, 0, pile_window);
    p.state = r.state;
    const std::vector<double> time = cross_case::series(r.file, "time");
    const std::vector<double> kinetic = cross_case::series(r.file, "kinetic_energy");
    for (std::size_t k = 0; k < time.size(); ++k) {
        if (time[k] >= pile_window * scene.duration) {
            p.window_kinetic = std::max(p.window_kinetic, kinetic[k]);
        }
    }
    for (std::size_t i = 0; i < scene.grain_count(); ++i) {
        p.top = std::max(p.top, r.state.position[i].y() + 0.5 * scene.grains.diameter[i]);
    }
    return p;
}

double solid_fraction(const Scene<2>& scene, const State<2>& s, double c, double width) {
    double area = 0.0;
    for (std::size_t i = 0; i < scene.grain_count(); ++i) {
        area += grain_volume_below<2>(c - s.position[i].y(), 0.5 * scene.grains.diameter[i]);
    }
    return area / (width * c);
}

// Packing k of the pile: the file's grains (k = 0), or the same grains on the same lattice with
// their initial velocities drawn anew, uniform in [−0.1, 0.1]² as make_pile.py draws them, from
// a generator seeded by k (splitmix64: the same numbers on every platform). The grains land in a
// different order and settle into an independent packing: the fall is chaotic.
Scene<2> pile_packing(const Scene<2>& scene, std::size_t k) {
    Scene<2> packing = scene;
    if (k == 0) {
        return packing;
    }
    std::uint64_t x = 0x9e3779b97f4a7c15ULL * k;
    auto uniform = [&x] { // splitmix64 (Steele, Lea and Flood 2014), 53 bits in [0, 1)
        std::uint64_t z = (x += 0x9e3779b97f4a7c15ULL);
        z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
        z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
        return static_cast<double>((z ^ (z >> 31)) >> 11) * 0x1p-53;
    };
    for (Vec<2>& v : packing.initial.velocity) {
        v = Vec<2>(0.2 * uniform() - 0.1, 0.2 * uniform() - 0.1);
    }
    return packing;
}

// Running mean and variance (Welford).
struct RunningMoments {
    double n = 0.0, m = 0.0, s = 0.0;
    void add(double x) {
        n += 1.0;
        const double delta = x - m;
        m += delta / n;
        s += delta * (x - m);
    }
    double mean() const { return m; }
    double standard_deviation() const { return n > 1.0 ? std::sqrt(s / (n - 1.0)) : 0.0; }
};

// One quantity over the packings, md and cd, and their difference packing by packing. The two
// methods' packings separate after a few collisions, so each pair is two draws from the same
// population; pairing them by initial state is valid whether or not they stay correlated.
struct PileSample {
    RunningMoments md, cd, difference;
    void add(double x_md, double x_cd) {
        md.add(x_md);
        cd.add(x_cd);
        difference.add(x_md - x_cd);
    }
    double mean_difference() const { return difference.mean(); }
    double difference_error() const {
        return difference.standard_deviation() / std::sqrt(difference.n);
    }
};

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
    const Scene<2> file_scene = cross_case::load<2>(context, "pile_2d.toml");
    double weight = 0.0;
    for (double m : file_scene.grains.mass) {
        weight += m * file_scene.gravity.norm();
    }
    const double width = file_scene.walls[2].point.x() - file_scene.walls[1].point.x();
    const double d_mean = 1.0;
    const std::size_t packings = context.size == ValidationSize::quick ? 6 : 16;
    PileSample phi, coordination, floor, side;
    std::size_t at_rest_md = 0, at_rest_cd = 0;
    for (std::size_t k = 0; k < packings; ++k) {
        const Scene<2> scene = pile_packing(file_scene, k);
        const std::string tag = "pile-" + std::to_string(k);
        const Pile md = settle(scene, "md", context, tag);
        const Pile cd = settle(scene, "cd", context, tag);
        for (const Pile* p : {&md, &cd}) {
            const std::string m = p->measures.method + ", packing " + std::to_string(k);
            out.within(m + ": kinetic energy at the end / (n m g d)",
                       p->measures.kinetic_energy / (weight * d_mean), 0.0, 1e-4,
                       "settled: the pile is at rest");
            // The loads balance the weight in a pile at rest; one that still moves in the window
            // (a late avalanche, a rolling rattler) carries its grains' m a as well.
            if (p->window_kinetic <= pile_rest * weight * d_mean) {
                out.relative(m + ": vertical load on the walls Σ F_y (mean over t ≥ 6.8)",
                             -p->measures.wall_force_vector[1], weight, 1e-3,
                             "the weight Σ m g of a pile at rest (floor and wall friction "
                             "together)");
                ++(p == &md ? at_rest_md : at_rest_cd);
            } else {
                out.notes.push_back(m + ": still moving over t ≥ 6.8 (largest kinetic energy " +
                                    g(p->window_kinetic / (weight * d_mean)) +
                                    " n m g d): its wall loads are not checked against the "
                                    "weight");
            }
        }
        const double c = 0.3 * (md.top + cd.top);
        phi.add(solid_fraction(scene, md.state, c, width),
                solid_fraction(scene, cd.state, c, width));
        coordination.add(md.measures.coordination, cd.measures.coordination);
        floor.add(md.measures.wall_forces[0] / weight, cd.measures.wall_forces[0] / weight);
        side.add((md.measures.wall_forces[1] + md.measures.wall_forces[2]) / weight,
                 (cd.measures.wall_forces[1] + cd.measures.wall_forces[2]) / weight);
    }
    const std::string over = " over " + std::to_string(packings) + " packings";
    for (const auto& [method, count] : {std::pair{"md", at_rest_md}, {"cd", at_rest_cd}}) {
        out.within(std::string(method) + ": packings at rest over t ≥ 6.8, fraction",
                   static_cast<double>(count) / static_cast<double>(packings), 0.5, 1.0,
                   "at least half the packings have settled by then (README §3)");
    }
    // Paired by packing, the mean difference over K packings is t-distributed with K − 1 degrees
    // of freedom about the methods' true difference: zero if they give the same packings
    // statistically, which is the claim. Each quantity is tested at 99 %.
    const double t = student_t_99(packings - 1);
    const std::string rule = "md − cd, paired by packing: |mean| ≤ t₀.₉₉(" +
                             std::to_string(packings - 1) + ") = " + g(t) +
                             " standard errors of the mean difference (README §3)";
    out.absolute("md − cd: Φ below 0.6 h, mean" + over, phi.mean_difference(), 0.0,
                 t * phi.difference_error(), rule);
    out.absolute("md − cd: z*, mean" + over, coordination.mean_difference(), 0.0,
                 t * coordination.difference_error(), rule);
    out.absolute("md − cd: floor load / weight, mean" + over, floor.mean_difference(), 0.0,
                 t * floor.difference_error(), rule);
    for (const auto& [name, sample] : {std::pair<std::string, const PileSample*>{"Φ", &phi},
                                       {"z*", &coordination},
                                       {"floor load / weight", &floor},
                                       {"side-wall normal loads / weight", &side}}) {
        out.notes.push_back(name + over + ": md " + g(sample->md.mean()) + " ± " +
                            g(sample->md.standard_deviation()) + ", cd " + g(sample->cd.mean()) +
                            " ± " + g(sample->cd.standard_deviation()) +
                            " (standard deviations between packings); md − cd " +
                            g(sample->mean_difference()) + " ± " + g(sample->difference_error()) +
                            " (standard error)");
    }
    out.notes.push_back("side-wall loads are not asserted: they depend on how friction was "
                        "mobilised while the pile settled, and so does the floor's share of the "
                        "weight packing by packing (README §3)");
    return out;
}

ValidationOutcome cross_incline(const ValidationContext& context) {
    ValidationOutcome out;
    incline<2>(context, out);
    incline<3>(context, out);
    return out;
}

} // namespace grains
