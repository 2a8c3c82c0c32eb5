// The full sweeps of Chung & Ooi (2011) tests 3–7 with md (hidden: tag [.][long]; about 10 s in
// the release build), with the assertions of the fast cases at every point, and the result
// tables that validation/md/chung_ooi/plot.py draws:
//
//     build/release/tests/grains_tests "[chung-ooi-sweep]"
//     /usr/bin/python3 validation/md/chung_ooi/plot.py
//
// Tables go to build/chung_ooi/ under the source tree (test3.csv … test7.csv, one row a point).
#include "tests/solvers/md/chung_ooi_oblique.hpp"

#include <catch2/catch.hpp>

#include <cmath>
#include <fstream>
#include <string>
#include <vector>

using namespace grains;
using namespace grains::chung_ooi;

namespace {

std::filesystem::path table_path(const std::string& name) {
    const std::filesystem::path dir =
        std::filesystem::path(GRAINS_SOURCE_DIR) / "build" / "chung_ooi";
    std::filesystem::create_directories(dir);
    return dir / name;
}

std::vector<double> geometric(double first, double last, int count) {
    std::vector<double> v;
    for (int k = 0; k < count; ++k) {
        v.push_back(first * std::pow(last / first, static_cast<double>(k) / (count - 1)));
    }
    return v;
}

// Energy-balance change over the impact, relative to the initial kinetic energy.
double relative_energy_change(const ObliqueResult& o, const Vec<3>& v0, double w0) {
    return o.impact.energy_change / (0.5 * o.mass * v0.squaredNorm() + 0.5 * o.inertia * w0 * w0);
}

void check_sliding_point(const ObliqueResult& o) {
    CHECK(o.tangential_impulse == Approx(o.friction * o.impact.elastic_impulse).epsilon(1e-9));
    CHECK(o.spin_change == Approx(o.friction * o.impact.elastic_moment / o.inertia).epsilon(1e-9));
    const double lever = o.impact.elastic_moment / (o.radius * o.impact.elastic_impulse);
    CHECK(lever <= 1.0);
    CHECK(lever >= 1.0 - o.impact.max_overlap / (2 * o.radius));
}

} // namespace

TEST_CASE("Chung & Ooi test 3 sweep: e from 0.01 to 1", "[.][long][chung-ooi-sweep]") {
    std::ofstream out(table_path("test3.csv"));
    out << "material,e_requested,e_measured,contact_steps\n";
    std::vector<double> es = {0.01, 0.02, 0.03, 0.05, 0.07};
    for (int k = 2; k <= 20; ++k) {
        es.push_back(0.05 * k);
    }
    for (const char* material : {"al_oxide", "cast_iron"}) {
        for (double e : es) {
            INFO(material << ", e = " << e);
            const Scene<3> scene =
                load(std::string("test3_") + material, {"law.restitution=" + number(e)});
            const Impact<3> r = measure_impact(scene, scene.duration);
            const double measured = -r.velocity[0].z() / scene.initial.velocity[0].z();
            CHECK(measured == Approx(e).epsilon(1e-2));
            out << material << ',' << number(e) << ',' << number(measured) << ',' << r.contact_steps
                << '\n';
        }
    }
}

TEST_CASE("Chung & Ooi test 4 sweep: incident angle 1-89 degrees", "[.][long][chung-ooi-sweep]") {
    std::ofstream out(table_path("test4.csv"));
    out << "angle,e_t,spin,rebound_angle,gross_sliding,ref_e_t,ref_spin,ref_rebound_angle,"
           "elastic_over_normal_impulse,energy_change\n";
    for (int k = 0; k < 45; ++k) {
        const double angle = 1.0 + 2.0 * k;
        INFO("incident angle " << angle << "°");
        const ObliqueResult o = test4_impact(angle);
        const ObliqueResult ref = test4_reference(angle);
        if (o.impact.gross_sliding()) {
            check_sliding_point(o);
        } else {
            CHECK(o.tangential_restitution == Approx(ref.tangential_restitution).margin(5e-3));
            CHECK(o.published_spin == Approx(ref.published_spin).margin(3.6));
        }
        CHECK(o.normal_restitution == Approx(o.restitution).epsilon(1e-2));
        out << number(angle) << ',' << number(o.tangential_restitution) << ','
            << number(o.published_spin) << ',' << number(o.rebound_angle) << ','
            << o.impact.gross_sliding() << ',' << number(ref.tangential_restitution) << ','
            << number(ref.published_spin) << ',' << number(ref.rebound_angle) << ','
            << number(o.impact.elastic_impulse / o.impact.normal_impulse) << ','
            << number(relative_energy_change(o, test4_velocity(angle), 0.0)) << '\n';
    }
}

TEST_CASE("Chung & Ooi test 5 sweep: V_st/(mu V_n) from 0.05 to 50", "[.][long][chung-ooi-sweep]") {
    std::ofstream out(table_path("test5.csv"));
    out << "material,x,spin,gross_sliding,ref_spin,recoil,energy_change,variant_half_stiffness\n";
    for (const char* material : {"steel", "polyethylene"}) {
        for (double x : geometric(0.05, 50.0, 40)) {
            INFO(material << ", x = " << x);
            const ObliqueResult o = test5_impact(material, x);
            const ObliqueResult ref = test5_reference(material, x);
            if (o.impact.gross_sliding()) {
                check_sliding_point(o);
            } else {
                CHECK(o.published_quantity == Approx(ref.published_quantity).margin(1e-2));
            }
            const Vec<3>& v = o.impact.velocity[0];
            const double recoil = (v.y() + o.impact.spin[0].x() * o.radius) / (o.friction * v.z());
            const Vec<3> v0(0.0, x * o.friction * o.normal_speed, -o.normal_speed);
            out << material << ',' << number(x) << ',' << number(o.published_quantity) << ','
                << o.impact.gross_sliding() << ',' << number(ref.published_quantity) << ','
                << number(recoil) << ',' << number(relative_energy_change(o, v0, 0.0)) << ','
                << number(test5_reference(material, x, {0.5, 0.0}).published_quantity) << '\n';
        }
    }
}

TEST_CASE("Chung & Ooi test 6 sweep: x from 0.15 to 30", "[.][long][chung-ooi-sweep]") {
    std::ofstream out(table_path("test6.csv"));
    out << "material,x,beta,gross_sliding,ref_beta,energy_change,variant_tangential_damping\n";
    for (const char* material : {"al_alloy", "nylon"}) {
        for (double x : geometric(0.15, 30.0, 40)) {
            INFO(material << ", x = " << x);
            const ObliqueResult o = test6_impact(material, x);
            const ObliqueResult ref = test6_reference(material, x);
            if (o.impact.gross_sliding()) {
                check_sliding_point(o);
                CHECK(o.published_quantity == Approx(x - 1).margin(2e-3));
            } else {
                CHECK(o.published_quantity == Approx(ref.published_quantity).margin(1.5e-2));
            }
            const double vst = 3.5 * o.friction * (1 + o.restitution) * o.normal_speed / x;
            const Vec<3> v0(0.0, 0.0, -o.normal_speed);
            out << material << ',' << number(x) << ',' << number(o.published_quantity) << ','
                << o.impact.gross_sliding() << ',' << number(ref.published_quantity) << ','
                << number(relative_energy_change(o, v0, vst / o.radius)) << ','
                << number(test6_reference(material, x, {1.0, edem_tangential_damping(0.5)})
                              .published_quantity)
                << '\n';
        }
    }
}

TEST_CASE("Chung & Ooi test 7 sweep: spins 0.175-22.9 rad/s", "[.][long][chung-ooi-sweep]") {
    std::ofstream out(table_path("test7.csv"));
    out << "material,spin_before,spin_after,tangential_velocity_after,restitution\n";
    for (const char* material : {"al_alloy", "copper"}) {
        for (int k = 1; k <= 17; ++k) {
            // The Kratos sweep: ω = (V_n / R) tan θ, θ = 5°, 10°, …, 85°.
            const double spin = 2.0 * std::tan(radians(5.0 * k));
            INFO(material << ", ω = " << spin);
            const Scene<3> scene =
                load(std::string("test7_") + material,
                     {"grain.0.angular_velocity=" + vector3(Vec<3>(0, spin, 0)),
                      "grain.1.angular_velocity=" + vector3(Vec<3>(0, -spin, 0))});
            const Impact<3> r = measure_impact(scene, scene.duration);
            CHECK(r.spin[0] == Vec<3>(0, spin, 0));
            CHECK(r.velocity[0].z() == 0.0);
            const double e = (r.velocity[1].x() - r.velocity[0].x()) / 0.4;
            CHECK(e == Approx(0.5).epsilon(1e-2));
            out << material << ',' << number(spin) << ',' << number(r.spin[0].y()) << ','
                << number(r.velocity[0].z()) << ',' << number(e) << '\n';
        }
    }
}
