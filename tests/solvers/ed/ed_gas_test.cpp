// Validation cases 1–3 (validation/ed/README.md) on granular gases in periodic boxes:
//   1. elastic smooth gas: energy conserved to 10⁻¹² relative, momentum to round-off;
//   2. equations of state of elastic hard disks (Henderson) and spheres (Carnahan–Starling)
//      from the collisional virial;
//   3. homogeneous cooling at e_N = 0.9: Haff's law with the Enskog collision frequency.
// The fast variants run in CI; the "[.][long]" ones (the statistics: 10⁶ collisions, the
// EOS within 1 %) with
//     ./build/release/tests/grains_tests "[long]"
// Their tolerances come from the spread measured over seeds (docs/theory/ed.md, "Validation").
#include "core/observables.hpp"
#include "problems/gas/granular_gas.hpp"
#include "solvers/ed/event_driven.hpp"

#include <catch2/catch.hpp>

#include <cmath>
#include <numbers>

using namespace grains;

namespace {

template <int D>
double temperature(const Scene<D>& s, const State<D>& st) {
    return 2.0 * kinetic_energy(s, st) / (D * static_cast<double>(st.size()));
}

template <int D>
double number_density(const Scene<D>& s) {
    double v = 1.0;
    for (int a = 0; a < D; ++a) {
        v *= s.box.upper[a] - s.box.lower[a];
    }
    return static_cast<double>(s.grain_count()) / v;
}

// Contact value of the pair correlation: Carnahan–Starling (3D), Henderson (2D).
double contact_value(int D, double phi) {
    return D == 3 ? (1 - phi / 2) / std::pow(1 - phi, 3)
                  : (1 - 7 * phi / 16) / std::pow(1 - phi, 2);
}

// Compressibility factor Z = P/(n T): Carnahan–Starling, Henderson.
double equation_of_state(int D, double phi) {
    return D == 3 ? (1 + phi + phi * phi - phi * phi * phi) / std::pow(1 - phi, 3)
                  : (1 + phi * phi / 8) / std::pow(1 - phi, 2);
}

// Enskog collision frequency of a grain: 4 n σ² χ √(πT/m) (3D), 2 n σ χ √(πT/m) (2D).
template <int D>
double enskog_frequency(const Scene<D>& s, double phi, double T) {
    const double sigma = s.grains.diameter[0], m = s.grains.mass[0];
    const double prefactor = D == 3 ? 4 * sigma * sigma : 2 * sigma;
    return prefactor * number_density(s) * contact_value(D, phi) *
           std::sqrt(std::numbers::pi * T / m);
}

template <int D>
Scene<D> elastic_gas(std::size_t n, double phi, std::uint64_t seed) {
    GasSpec spec;
    spec.grains = n;
    spec.solid_fraction = phi;
    spec.seed = seed;
    Scene<D> s = granular_gas<D>(spec);
    s.ed.frame_collisions = 0;
    return s;
}

// Advances by steps of dt until `collisions` more collisions have been taken.
template <int D>
double run_collisions(EventDriven<D>& ed, State<D>& st, double t, double dt,
                      std::uint64_t collisions) {
    const std::uint64_t target = ed.engine().counts().collisions + collisions;
    while (ed.engine().counts().collisions < target) {
        t += dt;
        ed.advance(st, t);
    }
    return t;
}

template <int D>
void check_conservation(std::size_t n, double phi, std::uint64_t collisions) {
    const Scene<D> s = elastic_gas<D>(n, phi, 3);
    EventDriven<D> ed(s);
    State<D> st = s.initial;
    ed.start(st);
    const double e0 = kinetic_energy(s, st);
    Vec<D> p0 = Vec<D>::Zero();
    double p_scale = 0.0; // Σ m |v|: the size of the terms whose round-off the momentum carries
    for (std::size_t i = 0; i < n; ++i) {
        p0 += s.grains.mass[i] * st.velocity[i];
        p_scale += s.grains.mass[i] * st.velocity[i].norm();
    }
    run_collisions(ed, st, 0.0, 1.0, collisions);
    const double e1 = kinetic_energy(s, st);
    Vec<D> p1 = Vec<D>::Zero();
    for (std::size_t i = 0; i < n; ++i) {
        p1 += s.grains.mass[i] * st.velocity[i];
    }
    INFO("D = " << D << ", " << ed.engine().counts().collisions << " collisions: ΔE/E = "
                << (e1 - e0) / e0 << ", |ΔP|/Σm|v| = " << (p1 - p0).norm() / p_scale);
    CHECK(ed.engine().counts().collisions >= collisions);
    CHECK(std::abs(e1 - e0) < 1e-12 * e0);
    // Each collision moves ±P between two grains with one rounding each: a random walk of
    // about ε |P| per collision, far below 10⁻¹³ Σ m|v| for 10⁶ collisions.
    CHECK((p1 - p0).norm() < 1e-13 * p_scale);
    CHECK(ed.engine().dissipated_energy() == 0.0);
}

template <int D>
void check_equation_of_state(std::size_t n, double phi, double per_grain, double tolerance) {
    Scene<D> s = elastic_gas<D>(n, phi, 1);
    EventDriven<D> ed(s);
    State<D> st = s.initial;
    ed.start(st);
    const double T = temperature(s, st);
    // Intervals of about one collision per grain.
    const double dt = 1.0 / enskog_frequency<D>(s, phi, T);
    double t = run_collisions(ed, st, 0.0, dt, static_cast<std::uint64_t>(10 * n)); // melt
    const std::uint64_t target =
        ed.engine().counts().collisions + static_cast<std::uint64_t>(per_grain * n / 2);
    std::vector<double> row(ed.series_names().size());
    double sum = 0.0;
    int intervals = 0;
    while (ed.engine().counts().collisions < target) {
        t += dt;
        ed.advance(st, t);
        ed.series_values(row);
        sum += row[5]; // pressure over the interval
        ++intervals;
    }
    const double Z = sum / intervals / (number_density(s) * T);
    INFO("D = " << D << ", φ = " << phi << ": Z = " << Z << ", EOS " << equation_of_state(D, phi));
    CHECK(Z == Approx(equation_of_state(D, phi)).epsilon(tolerance));
    CHECK(std::abs(temperature(s, st) / T - 1) < 1e-12);
}

// Mean over `seeds` gases of T(t)/T_Haff(t) at `points` instants up to t_max t_0; returns the
// largest deviation.
template <int D>
double haff_deviation(std::size_t n, double phi, double e, double t_max, int seeds, int points) {
    std::vector<double> ratio(points, 0.0);
    for (int seed = 1; seed <= seeds; ++seed) {
        Scene<D> s = elastic_gas<D>(n, phi, static_cast<std::uint64_t>(seed));
        State<D> st = s.initial;
        {
            // Melt the lattice elastically: the contact value of the pair correlation, which
            // the Enskog frequency assumes, settles within a few collisions per grain.
            EventDriven<D> ed(s);
            ed.start(st);
            run_collisions(ed, st, 0.0, 1.0, static_cast<std::uint64_t>(5 * n));
        }
        Scene<D> c = s;
        c.initial = st;
        c.initial.time = 0.0;
        c.law.restitution = e;
        const double T0 = temperature(c, st);
        const double t0 = 2.0 * D / ((1 - e * e) * enskog_frequency<D>(c, phi, T0));
        EventDriven<D> ed(c);
        State<D> cool = c.initial;
        ed.start(cool);
        for (int k = 1; k <= points; ++k) {
            const double t = t_max * t0 * k / points;
            ed.advance(cool, t);
            ratio[k - 1] += temperature(c, cool) / (T0 / std::pow(1 + t / t0, 2)) / seeds;
        }
    }
    double worst = 0.0;
    for (int k = 0; k < points; ++k) {
        worst = std::max(worst, std::abs(ratio[k] - 1));
        UNSCOPED_INFO("D = " << D << ", t/t_0 = " << t_max * (k + 1) / points
                             << ": T/T_Haff = " << ratio[k]);
    }
    return worst;
}

} // namespace

TEST_CASE("elastic smooth gas: energy to 1e-12, momentum to round-off", "[solvers][ed][gas]") {
    check_conservation<2>(500, 0.3, 200000);
    check_conservation<3>(500, 0.3, 200000);
}

TEST_CASE("elastic smooth gas over 10^6 collisions", "[solvers][ed][gas][.][long]") {
    check_conservation<2>(2000, 0.3, 1000000);
    check_conservation<3>(2000, 0.3, 1000000);
}

TEST_CASE("equations of state of hard disks and spheres from the collision virial",
          "[solvers][ed][gas]") {
    // 500 grains, 100 collisions a grain: the spread of Z over seeds is 0.6 % (3D, φ = 0.4),
    // below; 3 % is five of those.
    for (double phi : {0.1, 0.2, 0.3, 0.4}) {
        check_equation_of_state<2>(500, phi, 100, 0.03);
        check_equation_of_state<3>(500, phi, 100, 0.03);
    }
}

TEST_CASE("equations of state within 1 %", "[solvers][ed][gas][.][long]") {
    for (double phi : {0.1, 0.2, 0.3, 0.4}) {
        check_equation_of_state<2>(2000, phi, 400, 0.01);
        check_equation_of_state<3>(2000, phi, 400, 0.01);
    }
}

// The cooling is slower than Haff's law with the Enskog frequency by an amount that grows
// with time and with 1 − e (the Sonine correction and velocity correlations, absent from the
// theory; docs/theory/ed.md gives the measurements): at e = 0.9 it stays within 1 % up to
// t = 2 t_0 in 3D, and reaches 1.4 % at t = t_0, 2.5 % at 2 t_0 in 2D, whatever the size of the
// box (the same with 500, 1000 and 4000 disks: not a clustering instability). The windows are
// where the theory holds to 2 %.
TEST_CASE("homogeneous cooling follows Haff's law", "[solvers][ed][gas]") {
    // Four gases of 2000 grains at φ = 0.05, e = 0.9: T down to 16 % (3D), 25 % (2D).
    CHECK(haff_deviation<2>(2000, 0.05, 0.9, 1.0, 4, 10) < 0.02);
    CHECK(haff_deviation<3>(2000, 0.05, 0.9, 1.5, 4, 10) < 0.02);
}

TEST_CASE("homogeneous cooling follows Haff's law with more statistics",
          "[solvers][ed][gas][.][long]") {
    CHECK(haff_deviation<2>(4000, 0.05, 0.9, 1.0, 16, 20) < 0.02);
    CHECK(haff_deviation<3>(4000, 0.05, 0.9, 2.0, 16, 20) < 0.02);
}
