// validation/boundaries, the periodic cell with md (and free flight, the exact reference): a grain
// crossing the Lees–Edwards boundary, a sheared elastic gas (its mean velocity profile, its
// viscous heating against the shear stress, its energy balance), a frictional pair in lasting
// contact across the boundary while the offset wraps, a lattice carried by a deforming cell, and
// a crystal of linear springs compressed by a stress-controlled cell to its analytic strain
// (validation/boundaries/README.md, docs/theory/boundaries.md).
#include "core/boundary_motion.hpp"
#include "core/run_loop.hpp"
#include "core/run_reader.hpp"
#include "core/scene_reader.hpp"
#include "core/time_statistics.hpp"
#include "solvers/free/free_flight.hpp"
#include "solvers/md/molecular_dynamics.hpp"

#include <catch2/catch.hpp>

#include <cmath>
#include <filesystem>
#include <memory>
#include <random>
#include <string>

using namespace grains;

namespace {

// A 2D Lees–Edwards cell [0, 10)², γ̇ given, no gravity, linear law k_n = 10⁴, elastic.
Scene<2> le_scene(double shear_rate, double duration, double interval) {
    Scene<2> s;
    s.duration = duration;
    s.output_interval = interval;
    s.law.kn = 1e4;
    s.law.restitution = 1.0;
    s.box.defined = true;
    s.box.lower = Vec<2>(0.0, 0.0);
    s.box.upper = Vec<2>(10.0, 10.0);
    s.box.periodic = {true, true};
    s.cell.defined = true;
    s.cell.shear_rate = shear_rate;
    return s;
}

template <class M>
RunResult<2> le_run(const Scene<2>& scene) {
    M method(scene);
    RunResult<2> r = run<2>(scene, method, RunOptions{});
    REQUIRE_FALSE(r.summary.failed);
    return r;
}

} // namespace

TEST_CASE("a grain crossing the Lees-Edwards boundary shifts by the offset and jumps by the "
          "velocity difference",
          "[md][free][boundary][lees_edwards]") {
    // One grain flying up at v = (0.3, 2) from y = 9 in a cell sheared at γ̇ = 0.25 (the image
    // above moves at γ̇ L = 2.5): it crosses the top face at t = 0.5 and re-enters at the bottom
    // shifted by −Δ(0.5) = −γ̇ L · 0.5 along x, its x velocity lowered by γ̇ L.
    Scene<2> s = le_scene(0.25, 1.0, 0.25);
    add_grain<2>(s, Vec<2>(5.0, 9.0), Vec<2>(0.3, 2.0), 0.5, 1.0);
    for (int method = 0; method < 2; ++method) {
        INFO((method == 0 ? "free" : "md"));
        const RunResult<2> r =
            method == 0 ? le_run<FreeFlight<2>>(s) : le_run<MolecularDynamics<2>>(s);
        const State<2>& f = r.state;
        // At t = 1: y = 9 + 2 − 10 = 1.
        CHECK(f.position[0].y() == Approx(1.0).margin(1e-12));
        CHECK(f.velocity[0].x() == Approx(0.3 - 2.5).margin(1e-12));
        CHECK(f.velocity[0].y() == Approx(2.0).margin(1e-12));
        CHECK(f.image[0].y() == 1);
        // Wherever a method wraps it (free at the instant t = 0.5, md at a list rebuild after
        // it), the grain then flies on its image's path: x = 5 + 0.3 t − Δ(t) at t = 1.
        CHECK(f.position[0].x() == Approx(5.0 + 0.3 - 2.5).margin(1e-12));
        // The velocity jump is the image's: in the frame of the mean flow u = γ̇ (y − 5), the
        // peculiar velocity is unchanged by the crossing: 0.3 − γ̇ (11 − 5) at the unwrapped
        // y = 11 of t = 1, and the same at the wrapped y = 1.
        const double peculiar_before = 0.3 - 0.25 * (11.0 - 5.0);
        const double peculiar_after = f.velocity[0].x() - 0.25 * (f.position[0].y() - 5.0);
        CHECK(peculiar_after == Approx(peculiar_before).margin(1e-12));
        CHECK(r.summary.last("cell_shear_displacement") == Approx(2.5).margin(1e-12));
    }
}

TEST_CASE("a lattice carried by a deforming cell stays on its affine map", "[free][boundary]") {
    // Grains flying at the mean flow of a cell at constant engineering strain rates, crossing its
    // faces: every grain stays at c + (x₀ − c)(1 + ε̇ t) (mod the cell), to round-off.
    Scene<2> s;
    s.duration = 2.0;
    s.output_interval = 0.5;
    s.box.defined = true;
    s.box.lower = Vec<2>(0.0, 0.0);
    s.box.upper = Vec<2>(8.0, 6.0);
    s.box.periodic = {true, true};
    s.cell.defined = true;
    s.cell.strain_rate = Vec<2>(0.2, -0.1);
    s.cell.initial_mean_flow = true;
    for (int i = 0; i < 8; ++i) {
        for (int j = 0; j < 6; ++j) {
            add_grain<2>(s, Vec<2>(0.5 + i, 0.5 + j), Vec<2>::Zero(), 0.2, 1.0);
        }
    }
    const RunResult<2> r = le_run<FreeFlight<2>>(s);
    const Vec<2> stretch(1.0 + 0.2 * 2.0, 1.0 - 0.1 * 2.0);
    const Vec<2> c(4.0, 3.0);
    CHECK(r.state.cell.length()[0] == Approx(8.0 * stretch[0]).epsilon(1e-15));
    for (std::size_t k = 0; k < s.grain_count(); ++k) {
        const Vec<2> expected = c + (s.initial.position[k] - c).cwiseProduct(stretch);
        const Vec<2> L = r.state.cell.length();
        const Vec<2> unwrapped =
            r.state.position[k] + r.state.image[k].cast<double>().cwiseProduct(L);
        CHECK((unwrapped - expected).norm() < 1e-13);
    }
}

namespace {

// A dilute elastic gas: 100 unit disks (φ ≈ 0.087) in a 30 × 30 Lees–Edwards cell at γ̇ = 0.05,
// started on the mean flow with thermal velocities of r.m.s. 0.2 (seeded).
Scene<2> sheared_gas() {
    Scene<2> s;
    s.duration = 410.0;
    s.output_interval = 0.5;
    s.law.kn = 1e4;
    s.law.restitution = 1.0;
    s.box.defined = true;
    s.box.lower = Vec<2>(0.0, 0.0);
    s.box.upper = Vec<2>(30.0, 30.0);
    s.box.periodic = {true, true};
    s.cell.defined = true;
    s.cell.shear_rate = 0.05;
    s.cell.initial_mean_flow = true;
    std::mt19937_64 rng(7);
    std::uniform_real_distribution<double> site(0.0, 1.0);
    std::normal_distribution<double> thermal(0.0, 0.2);
    for (int i = 0; i < 10; ++i) {
        for (int j = 0; j < 10; ++j) {
            const Vec<2> x(3.0 * i + 1.0 + site(rng), 3.0 * j + 1.0 + site(rng));
            add_grain<2>(s, x, Vec<2>(thermal(rng), thermal(rng)), 1.0, 1.0);
        }
    }
    return s;
}

} // namespace

TEST_CASE("a sheared elastic gas keeps a linear profile and heats at the shear stress times the "
          "rate",
          "[md][boundary][lees_edwards]") {
    const Scene<2> scene = sheared_gas();
    MolecularDynamics<2> md(scene);
    State<2> state = scene.initial;
    md.start(state); // puts the cell and the mean flow in place (BoundaryMotion::start)
    const std::vector<std::string> names = md.series_names();
    auto series = [&](const std::string& name) {
        std::vector<double> v(names.size());
        md.series_values(v);
        return v[static_cast<std::size_t>(std::find(names.begin(), names.end(), name) -
                                          names.begin())];
    };
    const double V = 900.0, rate = 0.05;
    const double balance0 = series("energy_balance");
    std::vector<double> stress_power, heating_rate; // per sample and per sampling interval
    double previous_work = 0.0;
    double sum_y = 0.0, sum_yy = 0.0, sum_v = 0.0, sum_yv = 0.0;
    std::size_t points = 0;
    FrameContacts<2> contacts;
    const double settle = 10.0, dt = 0.1;
    for (int k = 1; k * dt <= scene.duration + 1e-9; ++k) {
        md.advance(state, k * dt);
        const double work = series("boundary_work");
        if (state.time < settle - 1e-9) {
            continue;
        }
        if (!stress_power.empty()) {
            heating_rate.push_back((work - previous_work) / dt);
        }
        previous_work = work;
        // P_xy = (1/V) [Σ f_x ℓ_y + Σ m δv_x δv_y], compression positive.
        md.contacts(state, contacts);
        double pxy = 0.0;
        for (std::size_t c = 0; c < contacts.i.size(); ++c) {
            ImageCount<2> shift(contacts.shift[c][0], contacts.shift[c][1]);
            const Vec<2> l = state.position[contacts.j[c]] + state.cell.offset(shift) -
                             state.position[contacts.i[c]];
            pxy += contacts.force[c].x() * l.y();
        }
        for (std::size_t i = 0; i < state.size(); ++i) {
            const Vec<2> dv = state.velocity[i] - state.cell.affine_velocity(state.position[i]);
            pxy += scene.grains.mass[i] * dv.x() * dv.y();
            const double y = state.position[i].y() - 15.0;
            sum_y += y;
            sum_yy += y * y;
            sum_v += state.velocity[i].x();
            sum_yv += y * state.velocity[i].x();
            ++points;
        }
        stress_power.push_back(-(pxy / V) * rate * V);
    }
    // The mean velocity profile: the least-squares slope of v_x against y over every grain and
    // instant after the settling time is γ̇, within the scatter of a gas of r.m.s. thermal speed
    // ≈ 0.2–0.4 over ≈ 10⁵ samples of y spread over ±20 (a few 10⁻³ on the slope).
    const double np = static_cast<double>(points);
    const double slope = (sum_yv - sum_y * sum_v / np) / (sum_yy - sum_y * sum_y / np);
    CHECK(slope == Approx(rate).epsilon(0.1));
    // Viscous heating: the cell's work over [10, 410] is −⟨P_xy⟩ γ̇ V on average. Both sides are
    // time averages of correlated series, with standard errors by blocking
    // (core/time_statistics.hpp); the work is a sum of large random kicks (a crossing grain's
    // m γ̇ L δv_x is about the heating of a time unit), so the comparison's error is a third of
    // the heating: it detects a missing or doubled term (a factor 2), not a few per cent — the
    // energy balance below is the exact check of the cell's work.
    const BlockedMean power = blocked_mean(stress_power), heating = blocked_mean(heating_rate);
    const double se = std::hypot(power.standard_error, heating.standard_error);
    INFO("heating " << heating.mean << " ± " << heating.standard_error << ", stress power "
                    << power.mean << " ± " << power.standard_error << ", slope " << slope);
    CHECK(heating.mean > 0.0);
    CHECK(se < 0.5 * heating.mean);
    CHECK(std::abs(power.mean - heating.mean) < 3.0 * se);
    // Energy balance: mechanical + elastic − the cell's work is constant (elastic, frictionless:
    // nothing dissipated), to the integrator's error: 10⁻³ of the work done.
    const double drift = series("energy_balance") - balance0;
    CHECK(std::abs(drift) < 1e-3 * series("boundary_work"));
}

namespace {

// A soft frictional pair (k_n = 1: a contact of τ_c ≈ 1.4) meeting at a slow approach with a
// small sliding velocity: in a Lees–Edwards cell across the y boundary (A under the top face, B
// above the bottom face, B moving at A's velocity minus the jump γ̇ L = 10), or the same relative
// configuration in the middle of a cell at rest. The cell is 2.5 long: the offset wraps every
// 0.25, five times during the contact.
Scene<2> bound_pair(bool across) {
    Scene<2> s = le_scene(across ? 1.0 : 0.0, 2.0, 0.05);
    s.cell.defined = across;
    s.box.upper = Vec<2>(2.5, 10.0);
    s.law.kn = 1.0;
    s.law.friction = 0.5;
    s.law.restitution = 0.5;
    const Vec<2> va(2.0, 0.025), vb(2.02, -0.025);
    if (across) {
        add_grain<2>(s, Vec<2>(1.25, 9.5), va, 1.0, 1.0);
        add_grain<2>(s, Vec<2>(1.25, 0.5), vb - Vec<2>(10.0, 0.0), 1.0, 1.0);
    } else {
        add_grain<2>(s, Vec<2>(1.25, 4.5), va, 1.0, 1.0);
        add_grain<2>(s, Vec<2>(1.25, 5.5), vb, 1.0, 1.0);
    }
    return s;
}

} // namespace

TEST_CASE("a frictional pair in lasting contact across the Lees-Edwards boundary keeps its "
          "history while the offset wraps",
          "[md][boundary][lees_edwards]") {
    const Scene<2> across = bound_pair(true), inside = bound_pair(false);
    MolecularDynamics<2> md_across(across), md_inside(inside);
    State<2> sa = across.initial, si = inside.initial;
    md_across.start(sa);
    md_inside.start(si);
    FrameContacts<2> ca, ci;
    double largest_tangential = 0.0;
    int touching = 0;
    std::int64_t wraps_in_contact = 0;
    for (int k = 1; k <= 40; ++k) {
        md_across.advance(sa, 0.05 * k);
        md_inside.advance(si, 0.05 * k);
        md_across.contacts(sa, ca);
        md_inside.contacts(si, ci);
        REQUIRE(ca.i.size() == ci.i.size());
        if (ci.i.empty()) {
            continue;
        }
        ++touching;
        wraps_in_contact = sa.cell.shear_wraps;
        // The same pair dynamics up to the round-off of positions 5 and 10 apart and of the
        // offsets (10⁻¹⁵ relative), grown over a few hundred steps: agreement to 10⁻⁹.
        const Vec<2> fa = ca.force[0], fi = ci.force[0];
        CHECK((fa - fi).norm() < 1e-9 * fi.norm());
        CHECK(std::abs(ca.gap[0] - ci.gap[0]) < 1e-12);
        const Vec<2> t(-ci.normal[0].y(), ci.normal[0].x());
        largest_tangential = std::max(largest_tangential, std::abs(fi.dot(t)) / fi.norm());
    }
    // The contact lasted over most of the run (τ_c ≈ 1.4 of 2), the tangential spring carried a
    // force (a tenth of the contact force at least), and the offset wrapped past L at least four
    // times while the two grains touched (Δ̇ = 10, L = 2.5).
    CHECK(touching >= 20);
    CHECK(largest_tangential > 0.1);
    CHECK(wraps_in_contact >= 4);
}

TEST_CASE("a crystal of linear springs under a pressure target comes to its analytic strain",
          "[md][boundary][cell]") {
    // A triangular crystal of 4 × 4 unit disks, touching (a₀ = d = 1), frictionless linear
    // springs k_n = 10⁴, in a cell whose two axes follow σ_aa → P = 10. At rest each contact
    // carries f = k (d − a) and the stress is σ = (1/A) Σ f ℓ ⊗ n = √3 f / a 𝟙
    // (docs/theory/boundaries.md, "Crystal"), so a = √3 k d / (√3 k + P): a strain
    // ε = a/a₀ − 1 = −5.77·10⁻⁴ on both axes, to be met within 0.5 %.
    Scene<2> s;
    s.duration = 15.0;
    s.output_interval = 0.5;
    s.law.kn = 1e4;
    s.law.restitution = 0.1;
    const double h = std::sqrt(3.0) / 2.0;
    s.box.defined = true;
    s.box.lower = Vec<2>(0.0, 0.0);
    s.box.upper = Vec<2>(4.0, 4.0 * h);
    s.box.periodic = {true, true};
    s.cell.defined = true;
    s.cell.control = {CellControl::stress, CellControl::stress};
    s.cell.stress = Vec<2>(10.0, 10.0);
    // η/M (M ≈ 2·10⁴, the stiffness of the contacts across a face per unit strain) of 0.5 s,
    // more than ten times the time sound takes to cross the cell: the cell's response lags the
    // crystal's by that crossing time, and on an 8 × 8 crystal η = 4000 chatters
    // (docs/theory/boundaries.md).
    s.cell.stress_viscosity = 10000.0;
    for (int j = 0; j < 4; ++j) {
        for (int i = 0; i < 4; ++i) {
            add_grain<2>(s, Vec<2>(0.25 + i + 0.5 * (j % 2), (0.5 + j) * h), Vec<2>::Zero(), 1.0,
                         1.0);
        }
    }
    const std::filesystem::path file = std::filesystem::temp_directory_path() /
                                       ("grains_crystal_" + std::to_string(getpid()) + ".h5");
    MolecularDynamics<2> md(s);
    const RunResult<2> r = run<2>(s, md, RunOptions{file, {}, nullptr});
    REQUIRE_FALSE(r.summary.failed);
    {
        // The cell follows the stress of every step: at each output instant the stress it last
        // saw (one step before) is the instant's measured stress, to a small part of the change
        // over an interval (not the stress of the instant before).
        const RunReader reader(file);
        const std::vector<double> seen = reader.read_series("cell_stress_x");
        const std::vector<double> measured = reader.read_series("stress_xx");
        for (std::size_t k = 2; k < 8; ++k) {
            INFO("row " << k);
            CHECK(std::abs(seen[k] - measured[k]) <=
                  0.05 * std::abs(measured[k] - measured[k - 1]));
        }
    }
    std::filesystem::remove(file);
    std::filesystem::remove(std::filesystem::path(file).replace_extension(".xdmf"));
    const double k = 1e4, P = 10.0;
    const double strain = std::sqrt(3.0) * k / (std::sqrt(3.0) * k + P) - 1.0;
    const Vec<2> L = r.state.cell.length();
    INFO("strain " << L[0] / 4.0 - 1.0 << ", " << L[1] / (4.0 * h) - 1.0 << " for " << strain);
    CHECK(L[0] / 4.0 - 1.0 == Approx(strain).epsilon(5e-3));
    CHECK(L[1] / (4.0 * h) - 1.0 == Approx(strain).epsilon(5e-3));
    CHECK(r.summary.last("cell_stress_x") == Approx(P).epsilon(1e-3));
    CHECK(r.summary.last("cell_stress_y") == Approx(P).epsilon(1e-3));
    CHECK(r.summary.last("kinetic_energy") < 1e-12);
}
