// core/measurements.hpp on hand-made states and contacts: the region between walls and its
// excluded layers, the parts of grains and branches inside it, mobilisation, profiles that add
// up to the region, boundary grains kept as walls by the rattler removal, and the tensors and
// profiles of a run file.
#include "core/measurements.hpp"
#include "core/run_loop.hpp"
#include "solvers/md/molecular_dynamics.hpp"

#include <catch2/catch.hpp>

#include <hdf5.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <numbers>
#include <tuple>
#include <unistd.h>

using namespace grains;

namespace {

// Disks of diameter 1 between a floor at y = 0 and a lid at y = 10, periodic along x over 10.
Scene<2> channel(const std::vector<Vec<2>>& centres) {
    Scene<2> s;
    s.duration = 1.0;
    s.output_interval = 1.0;
    s.box.defined = true;
    s.box.lower = Vec<2>(0.0, -1.0);
    s.box.upper = Vec<2>(10.0, 11.0);
    s.box.periodic = {true, false};
    Wall<2> floor, lid;
    floor.point = Vec<2>(0.0, 0.0);
    floor.normal = Vec<2>(0.0, 1.0);
    lid.point = Vec<2>(0.0, 10.0);
    lid.normal = Vec<2>(0.0, -1.0);
    s.walls = {floor, lid};
    s.initial.wall_point = {floor.point, lid.point};
    for (const Vec<2>& x : centres) {
        add_grain<2>(s, x, Vec<2>::Zero(), 1.0, 1.0);
    }
    return s;
}

State<2> state_of(const Scene<2>& s) {
    State<2> st = s.initial;
    st.cell.lower = s.box.lower;
    st.cell.upper = s.box.upper;
    st.cell.periodic = s.box.periodic;
    return st;
}

void add_contact(FrameContacts<2>& c, std::uint32_t i, std::uint32_t j, const Vec<2>& normal,
                 const Vec<2>& force) {
    c.i.push_back(i);
    c.j.push_back(j);
    c.shift.push_back({0, 0});
    c.normal.push_back(normal);
    c.force.push_back(force);
    c.gap.push_back(0.0);
}

// Area of a disk of radius r centred at y below the line at height c, by the height of the part
// below (the closed form of a circular segment).
double disk_area_below(double y, double r, double c) {
    const double h = std::clamp(c - (y - r), 0.0, 2.0 * r);
    return r * r * std::acos((r - h) / r) - (r - h) * std::sqrt(std::max(0.0, 2 * r * h - h * h));
}

std::vector<double> measured(Measurements<2>& m, const State<2>& st, const FrameContacts<2>& c) {
    std::vector<double> out(m.series_names().size());
    m.measure(st, c, out);
    return out;
}

double value(const Measurements<2>& m, const std::vector<double>& out, const std::string& name) {
    const std::vector<std::string> names = m.series_names();
    const auto at = std::find(names.begin(), names.end(), name);
    REQUIRE(at != names.end());
    return out[static_cast<std::size_t>(at - names.begin())];
}

} // namespace

TEST_CASE("measurements: the region between walls, its excluded layers and the parts inside it",
          "[core][measurements]") {
    // Grains 0 (y = 5) and 1 (y = 6) press on each other inside the region [1, 9) left by one
    // excluded layer; 2 (y = 8.75) and 3 (y = 9.75) across its upper plane, their branch a
    // quarter inside; 4 sits on the lower plane, half inside; 5 presses on the lid.
    Scene<2> s = channel({{2, 5}, {2, 6}, {5, 8.75}, {5, 9.75}, {8, 1}, {8, 9.5}});
    s.law.friction = 0.5;
    s.measure.excluded_layers = 1.0;
    State<2> st = state_of(s);
    FrameContacts<2> c;
    add_contact(c, 0, 1, Vec<2>(0, 1), Vec<2>(0, 2));
    add_contact(c, 2, 3, Vec<2>(0, 1), Vec<2>(1, 2)); // at the Coulomb limit: 1 = 0.5 × 2
    add_contact(c, 5, 6 + 1, Vec<2>(0, 1), Vec<2>(0, 3));
    Measurements<2> m(s);
    REQUIRE(m.axis() == 1);
    const std::vector<double> out = measured(m, st, c);
    const double V = 10.0 * 8.0;
    CHECK(value(m, out, "region_volume") == Approx(V));
    // σ_c = (1/V) Σ w f ⊗ ℓ: the pair inside wholly, the crossing pair by its quarter, the lid
    // contact (arm from y = 9.5 to 10) not at all.
    CHECK(value(m, out, "stress_contact_yy") == Approx((2.0 + 0.25 * 2.0) / V));
    CHECK(value(m, out, "stress_contact_xy") == Approx(0.25 * 1.0 / V));
    CHECK(value(m, out, "stress_contact_yx") == Approx(0.0).margin(1e-15));
    CHECK(value(m, out, "stress_kinetic_yy") == 0.0);
    // Φ: grains 0 and 1 whole, 4 half, 2 its part below 9; 3 and 5 outside.
    const double r = 0.5;
    const double solid = 2 * std::numbers::pi * r * r + std::numbers::pi * r * r / 2 +
                         disk_area_below(8.75, r, 9.0) + disk_area_below(9.75, r, 9.0);
    CHECK(value(m, out, "solid_fraction") == Approx(solid / V).epsilon(1e-12));
    // Mobilisation: weights 1 and 1/4, the second at the limit.
    CHECK(value(m, out, "mobilisation") == Approx(0.25 / 1.25));
    CHECK(value(m, out, "normal_stress") == Approx((2.5) / V));
    CHECK(value(m, out, "effective_friction") == Approx(0.125 / 2.5));
}

TEST_CASE("measurements: the profiles add up to the region", "[core][measurements]") {
    // A gap of 10 in 5 layers, no exclusion: layer volumes 20; every branch inside the gap.
    Scene<2> s = channel({{2, 0.5}, {2, 1.5}, {3, 3.9}, {3.5, 4.7}, {6, 7.5}, {6.5, 9.5}});
    s.measure.layer_thickness = 2.0;
    s.initial.velocity[2] = Vec<2>(1.0, 0.0);
    s.initial.velocity[3] = Vec<2>(3.0, 0.0);
    State<2> st = state_of(s);
    FrameContacts<2> c;
    add_contact(c, 0, 1, Vec<2>(0, 1), Vec<2>(0.1, 2));
    const Vec<2> n = Vec<2>(0.5, 0.8).normalized();
    add_contact(c, 2, 3, n, 3.0 * n);
    add_contact(c, 0, 6, Vec<2>(0, -1), Vec<2>(0, -4)); // the floor under grain 0
    Measurements<2> m(s);
    REQUIRE(m.layer_count() == 5);
    const std::vector<double> out = measured(m, st, c);
    const Profiles<2>& p = m.profiles();
    CHECK(p.lower == 0.0);
    CHECK(p.upper == 10.0);
    Tensor<2> sum = Tensor<2>::Zero();
    double solid = 0.0;
    for (std::size_t k = 0; k < p.size(); ++k) {
        sum += p.stress[k] * 20.0;
        solid += p.solid_fraction[k] * 20.0;
    }
    const double V = 100.0;
    for (int a = 0; a < 2; ++a) {
        for (int b = 0; b < 2; ++b) {
            const std::string name = std::string("stress_") + "xy"[a] + "xy"[b];
            CHECK(sum(a, b) / V == Approx(value(m, out, name)).epsilon(1e-12).margin(1e-15));
        }
    }
    CHECK(solid == Approx(6 * std::numbers::pi / 4).epsilon(1e-12));
    // The grains 2 and 3 share layer 1 ([2, 4)) and layer 2 ([4, 6)); each is its layer's only
    // free grain, so the layer's mean velocity is its own and its fluctuation zero.
    CHECK(p.velocity[1].x() == 1.0);
    CHECK(p.velocity[2].x() == 3.0);
    CHECK(p.velocity_fluctuation[1] == 0.0);
    CHECK(std::isnan(p.velocity[4].x()) == false); // grain 5 at y = 9.5
}

TEST_CASE("measurements: boundary grains are walls to the rattler removal",
          "[core][measurements]") {
    // A free grain pressed by two fixed grains from below and one from above (3 contacts, k = 3
    // without friction) is no rattler: boundary grains are never removed. Without them being
    // kept, removing any of them would take the free grain too.
    Scene<2> s = channel({{5, 5}, {4.5, 4.134}, {5.5, 4.134}, {5, 6}});
    for (std::size_t i = 1; i < 4; ++i) {
        s.grains.fixed[i] = 1;
    }
    State<2> st = state_of(s);
    FrameContacts<2> c;
    add_contact(c, 1, 0, Vec<2>(0.5, 0.866), Vec<2>(0.5, 0.866));
    add_contact(c, 2, 0, Vec<2>(-0.5, 0.866), Vec<2>(-0.5, 0.866));
    add_contact(c, 0, 3, Vec<2>(0, 1), Vec<2>(0, 1.732));
    add_contact(c, 1, 2, Vec<2>(1, 0), Vec<2>(1, 0)); // between two boundary grains: left out
    Measurements<2> m(s);
    const std::vector<double> out = measured(m, st, c);
    CHECK(value(m, out, "coordination") == 3.0);
    CHECK(value(m, out, "coordination_with_rattlers") == 3.0);
    CHECK(value(m, out, "rattler_fraction") == 0.0);
    // The fabric over the free grain's three grain–grain contacts.
    CHECK(value(m, out, "fabric_yy") == Approx((0.75 + 0.75 + 1.0) / 3).epsilon(1e-3));
}

TEST_CASE("measurements: a run file holds the stress tensors and the profiles",
          "[core][measurements]") {
    Scene<2> s = channel({{2, 0.5}, {2, 1.49}, {7, 0.5}});
    s.gravity = Vec<2>(0.0, -1.0);
    s.law.kn = 1e3;
    s.md.allow_initial_overlap = true;
    s.duration = 0.1;
    s.output_interval = 0.05;
    s.measure.layer_thickness = 2.5;
    validate(s);
    const std::filesystem::path file = std::filesystem::temp_directory_path() /
                                       ("grains_measure_" + std::to_string(getpid()) + ".h5");
    MolecularDynamics<2> md(s);
    const RunResult<2> r = run<2>(s, md, RunOptions{file, {}, nullptr});
    REQUIRE_FALSE(r.summary.failed);
    const hid_t f = H5Fopen(file.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
    REQUIRE(f >= 0);
    auto shape = [&](const char* path) {
        const hid_t d = H5Dopen2(f, path, H5P_DEFAULT);
        REQUIRE(d >= 0);
        const hid_t space = H5Dget_space(d);
        std::vector<hsize_t> dims(static_cast<std::size_t>(H5Sget_simple_extent_ndims(space)));
        H5Sget_simple_extent_dims(space, dims.data(), nullptr);
        H5Sclose(space);
        H5Dclose(d);
        return dims;
    };
    CHECK(shape("/series/stress") == std::vector<hsize_t>{3, 2, 2});
    CHECK(shape("/series/fabric") == std::vector<hsize_t>{3, 2, 2});
    CHECK(shape("/profiles/solid_fraction") == std::vector<hsize_t>{3, 4});
    CHECK(shape("/profiles/velocity") == std::vector<hsize_t>{3, 4, 2});
    CHECK(shape("/profiles/stress") == std::vector<hsize_t>{3, 4, 2, 2});
    // The tensor's last row is the 1-D components' last values.
    std::vector<double> stress(12);
    const hid_t d = H5Dopen2(f, "/series/stress", H5P_DEFAULT);
    H5Dread(d, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, stress.data());
    H5Dclose(d);
    H5Fclose(f);
    CHECK(stress[8 + 3] == r.summary.last("stress_yy"));
    CHECK(stress[8 + 1] == r.summary.last("stress_xy"));
    CHECK(r.summary.last("stress_yy") > 0.0);
    std::filesystem::remove(file);
    std::filesystem::remove(std::filesystem::path(file).replace_extension(".xdmf"));
}

TEST_CASE("measurements: a region emptied by its excluded layers keeps its profile layers, "
          "with no value",
          "[core][measurements]") {
    // The channel's gap of 10 less 6 layers each side: no region, 4 profile layers all the same.
    Scene<2> s = channel({{2, 0.5}, {2, 1.5}});
    s.measure.excluded_layers = 6.0;
    s.measure.layer_thickness = 2.5;
    State<2> st = state_of(s);
    Measurements<2> m(s);
    const std::vector<double> out = measured(m, st, FrameContacts<2>{});
    CHECK(std::isnan(value(m, out, "solid_fraction")));
    const Profiles<2>& p = m.profiles();
    REQUIRE(p.size() == 4);
    REQUIRE(p.stress.size() == 4);
    REQUIRE(p.inertial_number.size() == 4);
    for (std::size_t k = 0; k < 4; ++k) {
        CHECK(std::isnan(p.solid_fraction[k]));
        CHECK(std::isnan(p.stress[k](1, 1)));
    }
}

TEST_CASE("measurements: principal stresses of a tilted network in 3D", "[core][measurements]") {
    // Two contacts along orthogonal tilted normals n1, n2 with repulsive forces 3 n1 and 5 n2, in
    // a periodic box of volume 1000, unit grains: σ = (3 n1 n1ᵀ + 5 n2 n2ᵀ)/1000 (branches of
    // length 1), of eigenvalues 5/1000, 3/1000 and 0.
    Scene<3> s;
    s.duration = 1.0;
    s.output_interval = 1.0;
    s.box.defined = true;
    s.box.lower = Vec<3>::Zero();
    s.box.upper = Vec<3>::Constant(10.0);
    s.box.periodic = {true, true, true};
    for (const Vec<3>& x : {Vec<3>(5, 5, 5), Vec<3>(2, 2, 2), Vec<3>(8, 8, 8)}) {
        add_grain<3>(s, x, Vec<3>::Zero(), 1.0, 1.0);
    }
    State<3> st = s.initial;
    st.cell.lower = s.box.lower;
    st.cell.upper = s.box.upper;
    st.cell.periodic = s.box.periodic;
    const Vec<3> n1 = Vec<3>(1, 2, 2).normalized();
    const Vec<3> n2 = Vec<3>(2, 1, -2).normalized();
    FrameContacts<3> c;
    for (const auto& [j, n, f] : {std::tuple{1u, n1, 3.0}, std::tuple{2u, n2, 5.0}}) {
        c.i.push_back(0);
        c.j.push_back(j);
        c.shift.push_back({0, 0, 0});
        c.normal.push_back(n);
        c.force.push_back(f * n);
        c.gap.push_back(0.0);
    }
    Measurements<3> m(s);
    std::vector<double> out(m.series_names().size());
    m.measure(st, c, out);
    const std::vector<std::string> names = m.series_names();
    auto at = [&](const std::string& name) {
        return out[static_cast<std::size_t>(std::find(names.begin(), names.end(), name) -
                                            names.begin())];
    };
    CHECK(at("principal_stress_1") == Approx(5e-3).epsilon(1e-12));
    CHECK(at("principal_stress_2") == Approx(3e-3).epsilon(1e-12));
    CHECK(at("principal_stress_3") == Approx(0.0).margin(1e-15));
    CHECK(at("deviator_stress") == Approx(5e-3).epsilon(1e-12));
    CHECK(at("stress_xy") == Approx((3 * n1.x() * n1.y() + 5 * n2.x() * n2.y()) / 1000));
}
