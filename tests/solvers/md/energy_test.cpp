// validation/md/energy: md's energy bookkeeping. The series energy_balance = E_k + E_g + E_el +
// D − W stays constant in dissipative runs with friction and a moving wall, and converges with
// Δt; the dissipation of one collision is (1 − e_N²) of the relative kinetic energy
// (validation/md/energy/README.md).
#include "tests/solvers/md/md_validation_support.hpp"

#include "core/observables.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

using namespace grains;
using namespace grains::md_validation;

namespace {

// energy_balance over a run, relative to the energy that moved: E_k(0) + D(T) + |W(T)|.
struct Balance {
    double largest = 0.0; // largest |energy_balance(t) − energy_balance(0)| / scale
    double final = 0.0;   // the same at the end of the run
    double scale = 0.0;
    double sliding = 0.0; // largest number of sliding contacts seen
};

template <int D>
Balance balance_run(const std::string& file, double fraction, const std::string& friction = "") {
    std::vector<std::string> overrides = {"md.timestep_fraction=" + std::to_string(fraction)};
    if (!friction.empty()) {
        overrides.push_back("law.friction=" + friction);
    }
    const Scene<D> scene = load<D>(file, overrides);
    MolecularDynamics<D> md(scene);
    State<D> s = scene.initial;
    md.start(s);
    const std::vector<std::string> names = md.series_names();
    auto index = [&](const std::string& name) {
        return static_cast<std::size_t>(std::find(names.begin(), names.end(), name) -
                                        names.begin());
    };
    const std::size_t balance = index("energy_balance"), sliding = index("sliding_contacts");
    std::vector<double> row(names.size());
    md.series_values(row);
    Balance r;
    const double initial = row[balance];
    const double kinetic = kinetic_energy(scene, s);
    while (s.time < scene.duration - 0.5 * md.model().timestep) {
        step_once(md, s);
        md.series_values(row);
        r.largest = std::max(r.largest, std::abs(row[balance] - initial));
        r.sliding = std::max(r.sliding, row[sliding]);
    }
    r.final = std::abs(row[balance] - initial);
    r.scale = kinetic + row[index("dissipated_energy")] + std::abs(row[index("boundary_work")]);
    r.largest /= r.scale;
    r.final /= r.scale;
    return r;
}

// The balance at Δt = τ_c × 0.02, 0.01, 0.005.
template <int D>
std::vector<Balance> halvings(const std::string& file, const std::string& friction = "") {
    std::vector<Balance> out;
    for (double fraction : {0.02, 0.01, 0.005}) {
        out.push_back(balance_run<D>(file, fraction, friction));
        UNSCOPED_INFO(file << " at τ_c × " << fraction << ": largest balance error "
                           << out.back().largest << ", final " << out.back().final);
    }
    return out;
}

// One head-on collision: the dissipation D that md counts, against (1 − e_N²) of the relative
// kinetic energy and against the kinetic energy actually lost.
struct Collision {
    double dissipated = 0.0;
    double nominal = 0.0; // (1 − e_N²) E_rel
    double lost = 0.0;    // E_k(0) − E_k(end)
};

// The same with the contact start moved by `shift` of a step (grain 1, or the grain on the
// wall, placed further by shift × Δt × approach speed).
template <int D>
Collision one_collision(const std::string& file, double e, double fraction = 0.02,
                        double shift = 0.0) {
    std::vector<std::string> overrides = {"law.restitution=" + std::to_string(e),
                                          "md.timestep_fraction=" + std::to_string(fraction)};
    const Scene<D> probe = load<D>(file, overrides);
    const std::size_t moved = probe.grain_count() - 1;
    const double speed = probe.grain_count() == 1
                             ? probe.initial.velocity[0].norm()
                             : (probe.initial.velocity[0] - probe.initial.velocity[1]).norm();
    // The step at exactly τ_c × fraction: an output interval of one step and a duration of a
    // whole number of them (md lowers its step to land on the instants otherwise, and the
    // convergence ratio below needs Δt and Δt/2).
    const double dt = fraction * MolecularDynamics<D>(probe).model().collision_time;
    char interval[64], duration[64];
    std::snprintf(interval, sizeof interval, "output_interval=%.17g", dt);
    std::snprintf(duration, sizeof duration, "duration=%.17g", std::ceil(probe.duration / dt) * dt);
    overrides.push_back(interval);
    overrides.push_back(duration);
    Vec<D> x = probe.initial.position[moved];
    x.x() += shift * dt * speed; // away from the other body, in every scene used
    char position[128];
    std::snprintf(position, sizeof position, "grain.%zu.position=[%.17g, 0.0%s]", moved, x.x(),
                  D == 3 ? ", 0.0" : "");
    overrides.push_back(position);
    const Scene<D> scene = load<D>(file, overrides);
    MolecularDynamics<D> md(scene);
    State<D> s = scene.initial;
    md.start(s);
    // The centre of mass is at rest in these scenes (or the wall is): E_rel = E_k.
    const double kinetic = kinetic_energy(scene, s);
    md.advance(s, scene.duration);
    REQUIRE(series(md, "contacts") == 0.0);
    return {series(md, "dissipated_energy"), (1.0 - e * e) * kinetic,
            kinetic - kinetic_energy(scene, s)};
}

// The largest |D − loss| / D over 8 phases of the contact start across one step.
template <int D>
double largest_accounting_error(const std::string& file, double e, double fraction) {
    double largest = 0.0;
    for (int k = 0; k < 8; ++k) {
        const Collision c = one_collision<D>(file, e, fraction, k / 8.0);
        largest = std::max(largest, std::abs(c.dissipated - c.lost) / c.dissipated);
    }
    return largest;
}

} // namespace

// D counts α ḣ² Δt a step; the kinetic energy the scheme loses differs from it by O((ω₀Δt)²)
// per collision (measured +0.13 % to +0.63 % of D at τ_c/50, the most for e_N = 0.1, where
// α_N is largest), and the loss itself differs from (1 − e_N²) E_rel by the error of e_N
// (validation/md/collision). Tolerance 1 %. The difference D − loss is second order, with a
// coefficient that depends on where the contact starts and ends between steps: its largest
// value over the phases falls by 4 when Δt halves (measured 3.9–4.2 for e_N = 0.5), asserted
// in [3.4, 4.6] (the phases sampled at Δt and Δt/2 are not the same points of the envelope).
TEST_CASE("md energy: one collision dissipates (1 - e_N^2) of the relative kinetic energy",
          "[solvers][md][validation]") {
    auto check = [&]<int D>(const std::string& file) {
        for (double e : {0.9, 0.5, 0.1}) {
            const Collision c = one_collision<D>(file, e);
            INFO(file << ", e_N = " << e << ": D = " << c.dissipated
                      << ", (1 − e²) E_rel = " << c.nominal << ", lost " << c.lost);
            CHECK(relative_error(c.dissipated, c.nominal) < 1e-2);
            CHECK(relative_error(c.dissipated, c.lost) < 1e-2);
        }
        const double coarse = largest_accounting_error<D>(file, 0.5, 0.02);
        const double fine = largest_accounting_error<D>(file, 0.5, 0.01);
        INFO(file << ": largest |D − loss|/D " << coarse << " at τ_c/50, " << fine
                  << " at τ_c/100");
        CHECK(coarse / fine > 3.4);
        CHECK(coarse / fine < 4.6);
    };
    check.template operator()<2>("collision/equal_2d.toml");
    check.template operator()<3>("collision/equal_3d.toml");
    check.template operator()<2>("collision/wall_2d.toml");
    check.template operator()<3>("collision/wall_3d.toml");
}

// 100 disks with friction (μ = 0.5) and damping under gravity, a lid moving at (1, −0.1): at
// the default step the balance stays within 2e-3 of the energy that moved (E_k(0) + D + |W|,
// ≈ 80). Measured 4.0e-4. The bound is not derived: the run is chaotic (trajectories at Δt and
// Δt/2 part after a few collisions, so that its error does not converge cleanly: 4.0e-4,
// 3.8e-4, 2.1e-4 at τ_c/50, /100, /200) and its error is the sum of the first-order terms of
// the known-defect cases below, each measured on a clean case; 2e-3 is five times the
// measurement, and also holds at the finer steps.
TEST_CASE("md energy: the balance of a sheared frictional packing stays within 2e-3 (2D, "
          "linear)",
          "[solvers][md][validation]") {
    const std::vector<Balance> b = halvings<2>("energy/sheared_2d.toml");
    CHECK(b[0].sliding > 5);
    for (const Balance& r : b) {
        CHECK(r.largest < 2e-3);
    }
}

// A grain bouncing on a conveyor belt, not chaotic, measured at the end of the run (in flight
// after its second bounce, so that no contact is in progress): frictionless (D from the dashpot
// only) the balance converges at second order (ratio from τ_c/50 to τ_c/100 measured 5.0 in
// 2D, 4.3 in 3D: asserted > 3.2), with friction (linear law) at first order at least (3.1:
// asserted > 1.8; see the known-defect case below). The frictional error at τ_c/50 is 3.0e-3 of
// the energy scale: asserted below 5e-3.
TEST_CASE("md energy: the balance of a grain on a conveyor belt converges once the contacts "
          "end",
          "[solvers][md][validation]") {
    const Balance frictionless_2d[] = {balance_run<2>("energy/conveyor_2d.toml", 0.02, "0.0"),
                                       balance_run<2>("energy/conveyor_2d.toml", 0.01, "0.0")};
    const Balance frictionless_3d[] = {balance_run<3>("energy/conveyor_3d.toml", 0.02, "0.0"),
                                       balance_run<3>("energy/conveyor_3d.toml", 0.01, "0.0")};
    const Balance frictional_2d[] = {balance_run<2>("energy/conveyor_2d.toml", 0.02),
                                     balance_run<2>("energy/conveyor_2d.toml", 0.01)};
    INFO("final balance errors: frictionless 2D "
         << frictionless_2d[0].final << ", " << frictionless_2d[1].final << "; 3D "
         << frictionless_3d[0].final << ", " << frictionless_3d[1].final << "; frictional "
         << frictional_2d[0].final << ", " << frictional_2d[1].final);
    CHECK(frictionless_2d[0].final / frictionless_2d[1].final > 3.2);
    CHECK(frictionless_3d[0].final / frictionless_3d[1].final > 3.2);
    CHECK(frictional_2d[0].final / frictional_2d[1].final > 1.8);
    CHECK(frictional_2d[0].final < 5e-3);
}

// Known defect (validation/md/energy/README.md): with friction, md's energy_balance is first
// order, not the O(Δt²) solvers/md/md_forces.hpp states. By analysis: while a contact slides and
// its normal force changes, the friction dissipation is counted as ‖F_T‖ ‖F_trial − F_T‖/k_t,
// which differs from the work the slip does minus the change of the spring energy by terms
// ½ ΔF s Δt and ΔF²/(2 k_t) a step (ΔF the change of the Coulomb bound, s the slip speed):
// O(Δt²) a step, O(Δt) over a run. Measured on the conveyor (2D, linear): the final balance error,
// 9.5e-4, 3.6e-4, 1.6e-4 at τ_c/100, /200, /400, falls by 2.65 then 2.3 (second order: 4).
TEST_CASE("md energy: with friction the balance converges at second order (known defect)",
          "[solvers][md][validation][!shouldfail]") {
    const Balance a = balance_run<2>("energy/conveyor_2d.toml", 0.01);
    const Balance b = balance_run<2>("energy/conveyor_2d.toml", 0.005);
    const Balance c = balance_run<2>("energy/conveyor_2d.toml", 0.0025);
    INFO("final balance error " << a.final << ", " << b.final << ", " << c.final);
    CHECK(a.final / b.final > 3.2);
    CHECK(b.final / c.final > 3.2);
}

// Known defect: with Hertz–Mindlin friction the balance does not converge at all. The stored
// tangential energy ‖F_T‖²/(2 k_t) with k_t = 8 G* √(R* h) changes whenever h does, at fixed
// F_T and with no work done: the incremental Mindlin spring has no potential, and energy_balance
// moves by O(1) in Δt. Measured on the conveyor (3D): final error 1.2e-3, 3.0e-3, 3.7e-3 of
// the energy scale at τ_c/50, /100, /200 (frictionless: 1.3e-3, 3.0e-4).
TEST_CASE("md energy: with Hertz-Mindlin friction the balance converges (known defect)",
          "[solvers][md][validation][!shouldfail]") {
    const std::vector<Balance> b = halvings<3>("energy/conveyor_3d.toml");
    INFO("final balance error " << b[0].final << ", " << b[1].final << ", " << b[2].final);
    CHECK(b[0].final / b[1].final > 1.8);
    CHECK(b[1].final / b[2].final > 1.8);
}

// Known defect: energy_balance sampled during contacts carries an O(Δt) offset. At each step
// md adds the dashpot's α ḣ² Δt of the whole step to D when it evaluates the forces, before the
// second half-kick has taken that energy from the grains; a contact in progress thus shows
// ≈ ½ α ḣ² Δt too much, which comes back when the contact ends. The largest error over the run
// is therefore first order even without friction: on the frictionless conveyor (2D) 2.9e-2,
// 1.5e-2, 7.3e-3 of the energy scale at τ_c/50, /100, /200, reached at the first step of the
// first impact (the final errors, after the contacts: 2.5e-3, 5.1e-4).
TEST_CASE("md energy: the largest balance error over a run is second order (known defect)",
          "[solvers][md][validation][!shouldfail]") {
    const std::vector<Balance> b = halvings<2>("energy/conveyor_2d.toml", "0.0");
    INFO("largest balance error " << b[0].largest << ", " << b[1].largest << ", " << b[2].largest);
    CHECK(b[0].largest / b[1].largest > 3.2);
    CHECK(b[1].largest / b[2].largest > 3.2);
}
