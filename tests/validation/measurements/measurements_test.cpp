// The measurements' validation cases (validation/measurements/README.md): the stress and fabric
// of crystals of linear springs under a known strain, the weight carried by a bed at rest in md
// and cd, and the stress of ed's elastic hard-disk gas against its collision virial and n T.
#include "core/measurements.hpp"
#include "problems/gas/granular_gas.hpp"
#include "solvers/cd/contact_dynamics.hpp"
#include "solvers/ed/event_driven.hpp"
#include "solvers/md/molecular_dynamics.hpp"

#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>
#include <vector>

using namespace grains;

namespace {

// The measurements of `state` with the contacts `method` reports for it, by name.
template <int D>
struct Measured {
    std::vector<std::string> names;
    std::vector<double> values;
    double operator()(const std::string& name) const {
        const auto at = std::find(names.begin(), names.end(), name);
        REQUIRE(at != names.end());
        return values[static_cast<std::size_t>(at - names.begin())];
    }
};

template <int D>
Measured<D> measure_now(const Scene<D>& scene, Method<D>& method, const State<D>& state,
                        Measurements<D>& m) {
    FrameContacts<D> contacts;
    method.contacts(state, contacts);
    Measured<D> out{m.series_names(), std::vector<double>(m.series_names().size())};
    m.measure(state, contacts, out.values);
    (void)scene;
    return out;
}

// A rectangular lattice of n_a grains of diameter d along each axis a, spacing a_a < d, in a
// periodic box: every grain presses on its 2D neighbours with k (d − a_a).
template <int D>
Scene<D> rectangular_crystal(const Vec<D>& spacing, int per_axis, double d, double k) {
    Scene<D> s;
    s.duration = 1e-3;
    s.output_interval = 1e-3;
    s.law.kn = k;
    s.law.restitution = 1.0;
    s.md.allow_initial_overlap = true;
    s.box.defined = true;
    s.box.lower = Vec<D>::Zero();
    s.box.upper = per_axis * spacing;
    s.box.periodic.fill(true);
    const int count = D == 2 ? per_axis * per_axis : per_axis * per_axis * per_axis;
    for (int c = 0; c < count; ++c) {
        Vec<D> x;
        int rest = c;
        for (int a = 0; a < D; ++a) {
            x[a] = (rest % per_axis + 0.5) * spacing[a];
            rest /= per_axis;
        }
        add_grain<D>(s, x, Vec<D>::Zero(), d, 1.0);
    }
    validate(s);
    return s;
}

template <int D>
void check_crystal(const Vec<D>& spacing) {
    const double d = 1.0, k = 1e4;
    const Scene<D> scene = rectangular_crystal<D>(spacing, 4, d, k);
    MolecularDynamics<D> md(scene);
    State<D> state = scene.initial;
    md.start(state);
    Measurements<D> m(scene);
    const Measured<D> r = measure_now<D>(scene, md, state, m);
    const char* axis = "xyz";
    // σ_aa = k (d − a_a) a_a / Π_b a_b: one bond per grain along each axis, of branch a_a.
    const double cell = spacing.prod();
    for (int a = 0; a < D; ++a) {
        for (int b = 0; b < D; ++b) {
            const std::string name = std::string("stress_") + axis[a] + axis[b];
            INFO(name);
            const double expected = a == b ? k * (d - spacing[a]) * spacing[a] / cell : 0.0;
            CHECK(r(name) == Approx(expected).epsilon(1e-12).margin(1e-12 * k));
            CHECK(r(std::string("stress_kinetic_") + axis[a] + axis[b]) == 0.0);
            // The fabric of the lattice: its D bond directions, equally many.
            CHECK(r(std::string("fabric_") + axis[a] + axis[b]) ==
                  Approx(a == b ? 1.0 / D : 0.0).margin(1e-15));
        }
        CHECK(r(std::string("fabric_moment4_") + axis[a]) == Approx(1.0 / D));
    }
    const double grain = D == 2 ? std::numbers::pi * d * d / 4 : std::numbers::pi * d * d * d / 6;
    CHECK(r("solid_fraction") == Approx(grain / cell).epsilon(1e-12));
    CHECK(r("coordination") == 2.0 * D);
    CHECK(r("coordination_with_rattlers") == 2.0 * D);
    CHECK(r("rattler_fraction") == 0.0);
    double trace = 0.0;
    for (int a = 0; a < D; ++a) {
        trace += k * (d - spacing[a]) * spacing[a] / cell;
    }
    CHECK(r("pressure") == Approx(trace / D).epsilon(1e-12));
    // The principal stresses are the diagonal's, descending, and q their range.
    std::vector<double> diagonal;
    for (int a = 0; a < D; ++a) {
        diagonal.push_back(k * (d - spacing[a]) * spacing[a] / cell);
    }
    std::sort(diagonal.rbegin(), diagonal.rend());
    for (int a = 0; a < D; ++a) {
        CHECK(r("principal_stress_" + std::to_string(a + 1)) ==
              Approx(diagonal[static_cast<std::size_t>(a)]).epsilon(1e-12));
    }
    CHECK(r("deviator_stress") == Approx(diagonal.front() - diagonal.back()).epsilon(1e-10));
    CHECK(r("shear_stress") == Approx(0.0).margin(1e-12 * k));
}

} // namespace

TEST_CASE("measurements: a crystal of linear springs under a known strain has the analytic "
          "stress and the lattice's fabric",
          "[validation][measurements]") {
    check_crystal<2>(Vec<2>(0.99, 0.97));
    check_crystal<3>(Vec<3>(0.99, 0.98, 0.96));
}

namespace {

// A bed of equal disks (d = 1, ρ = 1) stacked hexagonally on a floor at y = 0, 10 across a
// periodic width of 10, `rows` rows, gravity −1: at rest, the vertical stress averaged over a
// layer [y_k, y_k + h) is (1/h) ∫ W(y) dy with W(y) = Σ_{y_i > y} m g / L the weight above y per
// unit width, i.e. Σ_i m g clamp(y_i − y_k, 0, h) / (L h) (each grain's weight acts at its
// centre and crosses the planes below it along the branches of the contact network).
Scene<2> hexagonal_bed(int rows) {
    Scene<2> s;
    s.gravity = Vec<2>(0.0, -1.0);
    s.box.defined = true;
    s.box.lower = Vec<2>(0.0, -1.0);
    s.box.upper = Vec<2>(10.0, 3.0 + rows);
    s.box.periodic = {true, false};
    Wall<2> floor;
    floor.point = Vec<2>(0.0, 0.0);
    floor.normal = Vec<2>(0.0, 1.0);
    s.walls.push_back(floor);
    s.initial.wall_point = {floor.point};
    const double row = std::sqrt(3.0) / 2.0;
    for (int r = 0; r < rows; ++r) {
        for (int c = 0; c < 10; ++c) {
            add_grain<2>(s, Vec<2>(std::fmod(c + 0.5 * (1 + r % 2), 10.0), 0.5 + r * row),
                         Vec<2>::Zero(), 1.0, 1.0);
        }
    }
    s.measure.layer_thickness = 1.0;
    return s;
}

// Out of equilibrium the force crossing a plane differs from the weight above it by the net
// forces (m a) of the grains above: the layer's stress is checked within Σ_i |F_i,y| clamp(y_i −
// y_k, 0, h)/(L h), F_i the net force on grain i from the frame's contacts and gravity, plus
// the kinetic part; `rest` bounds that allowance against the stress, so that a bed far from
// rest fails rather than passes on a wide allowance.
void check_weight_profile(const Scene<2>& scene, const State<2>& state, Method<2>& method,
                          const Measurements<2>& m, double rest) {
    const Profiles<2>& p = m.profiles();
    REQUIRE(p.size() > 3);
    FrameContacts<2> contacts;
    method.contacts(state, contacts);
    std::vector<Vec<2>> net(scene.grain_count());
    for (std::size_t i = 0; i < net.size(); ++i) {
        net[i] = scene.grains.mass[i] * scene.gravity;
    }
    for (std::size_t c = 0; c < contacts.size(); ++c) {
        net[contacts.i[c]] -= contacts.force[c];
        if (contacts.j[c] < scene.grain_count()) {
            net[contacts.j[c]] += contacts.force[c];
        }
    }
    const double h = (p.upper - p.lower) / static_cast<double>(p.size());
    const double L = 10.0;
    for (std::size_t k = 0; k < p.size(); ++k) {
        const double yk = p.lower + static_cast<double>(k) * h;
        double carried = 0.0, allowance = 0.0, kinetic = 0.0;
        for (std::size_t i = 0; i < scene.grain_count(); ++i) {
            const double part = std::clamp(state.position[i].y() - yk, 0.0, h);
            carried += scene.grains.mass[i] * part;
            allowance += std::abs(net[i].y()) * part;
            if (state.position[i].y() >= yk && state.position[i].y() < yk + h) {
                kinetic += scene.grains.mass[i] * state.velocity[i].squaredNorm();
            }
        }
        const double expected = carried / (L * h);
        allowance = allowance / (L * h) + kinetic / (L * h) + 1e-12 * expected;
        INFO("layer " << k << " at y = " << yk << ": allowance " << allowance);
        CHECK(allowance < rest * expected);
        CHECK(std::abs(p.stress[k](1, 1) - expected) <= allowance);
        CHECK(std::abs(p.stress[k](0, 1)) <= allowance);
    }
}

} // namespace

TEST_CASE("measurements: a bed at rest carries the weight above each layer, in md and cd",
          "[validation][measurements]") {
    SECTION("md") {
        // k_n = 10⁴ m g/d, e_N = 0.1: by t = 4 the bed has settled to a residual imbalance of
        // its forces below 10⁻³ of the stress they carry.
        Scene<2> scene = hexagonal_bed(8);
        scene.law.kn = 1e4;
        scene.law.restitution = 0.1;
        scene.duration = 4.0;
        scene.output_interval = 4.0;
        MolecularDynamics<2> md(scene);
        State<2> state = scene.initial;
        md.start(state);
        md.advance(state, scene.duration);
        Measurements<2> m(scene);
        const Measured<2> r = measure_now<2>(scene, md, state, m);
        // The horizontal contacts of the stack bear no force: 3 contacts in the bottom row (the
        // floor and two above), 4 in the six middle rows, 2 in the top one. Under gravity the
        // rattler criterion does not hold (docs/theory/measurements.md): held by its weight on
        // 2 contacts, the top row goes, and the removal runs down the frictionless stack.
        CHECK(r("coordination_with_rattlers") == Approx(290.0 / 80.0).epsilon(1e-15));
        CHECK(r("rattler_fraction") == 1.0);
        check_weight_profile(scene, state, md, m, 1e-3);
    }
    SECTION("cd") {
        // Rigid disks exactly touching: after a few steps the percussions over Δt balance the
        // weight to the solver's tolerance (10⁻¹⁰ on the natural-map residual).
        Scene<2> scene = hexagonal_bed(8);
        scene.cd.timestep = 1e-3;
        scene.cd.tolerance = 1e-12;
        scene.duration = 0.01;
        scene.output_interval = 0.01;
        ContactDynamics<2> cd(scene);
        State<2> state = scene.initial;
        cd.start(state);
        cd.advance(state, scene.duration);
        Measurements<2> m(scene);
        (void)measure_now<2>(scene, cd, state, m);
        check_weight_profile(scene, state, cd, m, 1e-6);
    }
}

TEST_CASE("measurements: cd's network is the last step's, whatever the output interval",
          "[validation][measurements]") {
    // The frictional bed at rest of the case above in cd, measured at t = 0.02 after intervals
    // of one step (the interval's mean force is the last step's) and of 20 steps: z, z*, the
    // rattlers, M and the fabric come from the forces of the last step
    // (FrameContacts::last_step_force), the same in both; the stress is the interval's mean.
    Scene<2> scene = hexagonal_bed(8);
    scene.law.friction = 0.3;
    scene.cd.timestep = 1e-3;
    scene.cd.tolerance = 1e-12;
    scene.duration = 0.02;
    scene.output_interval = 0.02;
    ContactDynamics<2> coarse(scene), fine(scene);
    State<2> a = scene.initial, b = scene.initial;
    coarse.start(a);
    coarse.advance(a, 0.02);
    fine.start(b);
    for (int k = 1; k <= 20; ++k) {
        fine.advance(b, 1e-3 * k);
    }
    FrameContacts<2> ca, cb;
    coarse.contacts(a, ca);
    fine.contacts(b, cb);
    REQUIRE(ca.size() > 0);
    REQUIRE(ca.last_step_force.size() == ca.size());
    CHECK(ca.interval_mean);
    // The last step's forces are the one-step interval's mean forces.
    REQUIRE(ca.size() == cb.size());
    double largest = 0.0;
    for (std::size_t c = 0; c < cb.size(); ++c) {
        largest = std::max(largest, cb.force[c].norm());
    }
    for (std::size_t c = 0; c < ca.size(); ++c) {
        CHECK(ca.i[c] == cb.i[c]);
        CHECK(ca.j[c] == cb.j[c]);
        CHECK((ca.last_step_force[c] - cb.force[c]).norm() <= 1e-9 * largest);
    }
    Measurements<2> ma(scene), mb(scene);
    const Measured<2> ra = measure_now<2>(scene, coarse, a, ma);
    const Measured<2> rb = measure_now<2>(scene, fine, b, mb);
    for (const char* name : {"coordination", "coordination_with_rattlers", "rattler_fraction",
                             "mobilisation", "fabric_xx", "fabric_yy", "fabric_xy"}) {
        INFO(name);
        CHECK(ra(name) == Approx(rb(name)).margin(1e-12));
    }
    CHECK(std::isfinite(ra("mobilisation")));
    CHECK(rb("coordination_with_rattlers") > 2.0);
    // The stresses are the intervals' means: the bed settles in its first steps, so the 20
    // steps' mean differs from the last step's, by less than the settling allows.
    CHECK(ra("stress_yy") == Approx(rb("stress_yy")).epsilon(0.2));
}

TEST_CASE("measurements: the stress of an elastic hard-disk gas is its collision virial plus n T",
          "[validation][measurements]") {
    GasSpec spec;
    spec.grains = 200;
    spec.solid_fraction = 0.3;
    spec.seed = 3;
    Scene<2> scene = granular_gas<2>(spec);
    // Zero total momentum, so that the region's mean velocity (the mean flow of a periodic cell
    // at rest) is zero and the kinetic part is Σ m v ⊗ v / V.
    Vec<2> p = Vec<2>::Zero();
    for (const Vec<2>& v : scene.initial.velocity) {
        p += v;
    }
    for (Vec<2>& v : scene.initial.velocity) {
        v -= p / static_cast<double>(scene.grain_count());
    }
    scene.ed.frame_collisions = 1 << 20; // every collision of an interval in its frame
    scene.duration = 40.0;
    scene.output_interval = 0.5;
    EventDriven<2> again(scene);
    State<2> state = scene.initial;
    again.start(state);
    Measurements<2> m(scene);
    const std::vector<std::string> own = again.series_names();
    const auto virial_at = static_cast<std::size_t>(
        std::find(own.begin(), own.end(), "virial_pressure") - own.begin());
    REQUIRE(virial_at < own.size());
    std::vector<double> row(own.size()), stress_pressure, virial_pressure;
    const double V = (scene.box.upper - scene.box.lower).prod();
    for (int k = 1; k * scene.output_interval <= scene.duration + 1e-9; ++k) {
        again.advance(state, k * scene.output_interval);
        again.series_values(row);
        const Measured<2> r = measure_now<2>(scene, again, state, m);
        // The kinetic part is n T of the instant, T = Σ m v²/(D n).
        double twice_kinetic = 0.0;
        for (std::size_t i = 0; i < state.size(); ++i) {
            twice_kinetic += scene.grains.mass[i] * state.velocity[i].squaredNorm();
        }
        CHECK((r("stress_kinetic_xx") + r("stress_kinetic_yy")) / 2 ==
              Approx(twice_kinetic / (2 * V)).epsilon(1e-12));
        stress_pressure.push_back(r("pressure"));
        virial_pressure.push_back(row[virial_at]);
    }
    // The collisional parts are the same sums; the kinetic parts differ by the fluctuation of
    // the instant's kinetic energy about its interval average, which an elastic gas keeps
    // constant: E_k is conserved, so the two pressures agree row by row to round-off.
    for (std::size_t k = 0; k < stress_pressure.size(); ++k) {
        INFO("row " << k);
        CHECK(stress_pressure[k] == Approx(virial_pressure[k]).epsilon(1e-9));
    }
    // With fewer records kept than an interval has collisions the sums are partial: the
    // force-based measurements are NaN, the kinetic part stays.
    Scene<2> short_frames = scene;
    short_frames.ed.frame_collisions = 10;
    EventDriven<2> truncated(short_frames);
    State<2> st = short_frames.initial;
    truncated.start(st);
    truncated.advance(st, short_frames.output_interval);
    Measurements<2> mt(short_frames);
    const Measured<2> r = measure_now<2>(short_frames, truncated, st, mt);
    CHECK(std::isnan(r("pressure")));
    CHECK(std::isnan(r("stress_contact_xy")));
    CHECK(std::isnan(r("coordination")));
    CHECK(r("stress_kinetic_xx") > 0.0);
    CHECK(r("solid_fraction") == Approx(0.3).epsilon(1e-12));
}
