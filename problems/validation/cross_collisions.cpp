// Cross-method cases 1 (binary collisions) and 5 (Newton's cradle), validation/cross/README.md.
//
// Case 1. Head-on collision of two equal disks (head_on_2d.toml): every method against the rigid
// closed form v' = ∓e v. Then a disk thrown down on a floor under gravity (drop_2d.toml): the
// rigid velocity after the bounce is v(t) = e v_i − g (t − t_i), with the impact time and speed
// of free fall, t_i = (v_i − v_0)/g, v_i = √(v_0² + 2 g s) for a gap s. ed must give it to
// round-off, cd to its step (the impact is resolved to one step Δt: the speed the Newton law
// sees is off by at most g Δt, the velocity after by (1 + e) g Δt), md to O(g τ_c) with
// τ_c = π √(m/k_n)/√(1 − ζ²): the error after the bounce is asserted to fall as k_n^(−1/2),
// and to stay below 2 g τ_c/|v| at the stiffest k_n,
// a slope in [−0.6, −0.4] of log error against log k_n, and the convergence written to
// cross_binary_collision.csv (plotted in docs/validation/cross.md).
//
// Case 5. Newton's cradle (cradle_2d.toml): the final velocities of each method, as notes; the
// checks are what each must conserve with e_N = 1 and μ = 0 — momentum for all three, the
// kinetic energy for ed (to round-off) and md (to its O(Δt²) error) — and ed's sequential
// answer (the impulse passes whole to the last disk), which is exact for rigid grains taken
// one collision at a time.
#include "core/observables.hpp"
#include "problems/cli/report_text.hpp"
#include "problems/validation/cross_cases.hpp"

#include <cmath>
#include <fstream>
#include <numbers>

namespace grains {

namespace {

std::string g(double x) {
    return report_text::number(x);
}

void head_on(const ValidationContext& context, ValidationOutcome& out) {
    const Scene<2> scene = cross_case::load<2>(context, "head_on_2d.toml");
    const double e = scene.law.restitution;
    // Method, relative tolerance on the post-collision speed, and why.
    const struct {
        const char* method;
        double tolerance;
        const char* why;
    } methods[] = {
        {"ed", 1e-12, "round-off"},
        {"cd", 1e-8, "cd's solver tolerance 1e-10 on the normalised residual"},
        {"md", 1e-3, "md's O(Δt²) error at τ_c/200 (validation/md: 0.5 % at τ_c/50)"},
    };
    for (const auto& m : methods) {
        const cross_case::MethodRun<2> r = cross_case::run<2>(scene, m.method, context, "head_on");
        out.relative(std::string(m.method) + ": head-on, velocity of grain 0 after",
                     r.state.velocity[0].x(), -e, m.tolerance,
                     std::string("rigid closed form −e v (") + m.why + ")");
    }
}

struct Drop {
    double v0, gap, gravity, e;
    double rigid(double t) const {
        const double vi = std::sqrt(v0 * v0 + 2.0 * gravity * gap);
        const double ti = (vi - v0) / gravity;
        return e * vi - gravity * (t - ti);
    }
};

void drop(const ValidationContext& context, ValidationOutcome& out) {
    const Scene<2> base = cross_case::load<2>(context, "drop_2d.toml");
    Drop d;
    d.v0 = -base.initial.velocity[0].y();
    d.gap = base.initial.position[0].y() - 0.5 * base.grains.diameter[0];
    d.gravity = -base.gravity.y();
    d.e = base.law.restitution;
    const double scale = d.rigid(base.duration);

    const cross_case::MethodRun<2> ed = cross_case::run<2>(base, "ed", context, "drop");
    out.relative("ed: velocity after the bounce", ed.state.velocity[0].y(), d.rigid(ed.state.time),
                 1e-10, "rigid bounce e v_i − g (t − t_i) (round-off)");
    const cross_case::MethodRun<2> cd = cross_case::run<2>(base, "cd", context, "drop");
    const double dt = base.cd.timestep;
    out.absolute("cd: velocity after the bounce", cd.state.velocity[0].y(), d.rigid(cd.state.time),
                 (1.0 + d.e) * d.gravity * dt,
                 "rigid bounce, within (1 + e) g Δt: the impact is resolved to one step");

    const bool full = context.size == ValidationSize::full;
    const std::vector<double> stiffness =
        full ? std::vector<double>{1e4, 3e4, 1e5, 3e5, 1e6, 3e6, 1e7, 3e7}
             : std::vector<double>{1e4, 1e5, 1e6};
    std::vector<double> log_k, log_error;
    const std::filesystem::path csv = context.scratch_dir / "cross_binary_collision.csv";
    std::ofstream table(csv);
    table << "kn,tau_c,md_velocity,rigid_velocity,error_vs_rigid,error_vs_cd\n";
    for (double kn : stiffness) {
        const Scene<2> scene = cross_case::load<2>(context, "drop_2d.toml", {"law.kn=" + g(kn)});
        const cross_case::MethodRun<2> md = cross_case::run<2>(scene, "md", context, "drop");
        const double v = md.state.velocity[0].y();
        const double error = std::abs(v - d.rigid(md.state.time)) / std::abs(scale);
        const double vs_cd = std::abs(v - cd.state.velocity[0].y()) / std::abs(scale);
        const double m = base.grains.mass[0];
        const double tau = std::numbers::pi * std::sqrt(m / kn);
        table << kn << ',' << tau << ',' << v << ',' << d.rigid(md.state.time) << ',' << error
              << ',' << vs_cd << '\n';
        log_k.push_back(std::log(kn));
        log_error.push_back(std::log(error));
        out.notes.push_back("drop, k_n = " + g(kn) + ": md's velocity after the bounce " + g(v) +
                            ", relative difference " + g(error) + " to the rigid bounce (ed) and " +
                            g(vs_cd) + " to cd");
    }
    out.files.push_back(csv);
    const double rate = cross_case::slope(log_k, log_error, -1e300, 1e300);
    out.within("md: convergence rate of the velocity after the bounce, d log err / d log k_n", rate,
               -0.6, -0.4, "O(g τ_c), τ_c ∝ k_n^(−1/2): slope −1/2");
    const double tau_stiffest =
        std::numbers::pi * std::sqrt(base.grains.mass[0] / stiffness.back());
    out.within("md: relative difference to the rigid bounce at k_n = " + g(stiffness.back()),
               std::exp(log_error.back()), 0.0, 2.0 * d.gravity * tau_stiffest / std::abs(scale),
               "at most 2 g τ_c/|v(t)|, τ_c = π√(m/k_n)");
}

} // namespace

ValidationOutcome cross_binary_collision(const ValidationContext& context) {
    ValidationOutcome out;
    head_on(context, out);
    drop(context, out);
    return out;
}

ValidationOutcome cross_newton_cradle(const ValidationContext& context) {
    ValidationOutcome out;
    const Scene<2> scene = cross_case::load<2>(context, "cradle_2d.toml");
    const double v0 = scene.initial.velocity[0].x();
    const double p0 = scene.grains.mass[0] * v0;
    const double e0 = kinetic_energy<2>(scene, scene.initial);
    const std::size_t n = scene.grain_count();
    for (const char* method : {"ed", "md", "cd"}) {
        const cross_case::MethodRun<2> r = cross_case::run<2>(scene, method, context, "cradle");
        double p = 0.0;
        std::string velocities;
        for (std::size_t i = 0; i < n; ++i) {
            p += scene.grains.mass[i] * r.state.velocity[i].x();
            velocities += (i ? ", " : "") + g(r.state.velocity[i].x());
        }
        const double energy = kinetic_energy<2>(scene, r.state);
        out.notes.push_back(std::string(method) + ": final velocities (" + velocities +
                            "), kinetic energy " + g(energy / e0) + " of the initial");
        const std::string m = method;
        out.relative(m + ": momentum", p, p0, 1e-9, "conserved (no external force)");
        if (m == "ed") {
            out.relative("ed: kinetic energy", energy, e0, 1e-12, "conserved (e_N = 1, round-off)");
            out.absolute("ed: velocity of the last disk", r.state.velocity[n - 1].x(), v0, 1e-12,
                         "sequential rigid collisions pass the impulse whole");
            out.absolute("ed: velocity of the striker", r.state.velocity[0].x(), 0.0, 1e-12,
                         "sequential rigid collisions pass the impulse whole");
        } else if (m == "md") {
            out.relative("md: kinetic energy", energy, e0, 1e-3,
                         "conserved by elastic springs, to md's O(Δt²) error at τ_c/50");
        }
    }
    return out;
}

} // namespace grains
