#pragma once
// The oblique Chung & Ooi (2011) cases (tests 4–6) as functions of their swept parameter, run by
// md or by the reference ODE of md's model, reduced to the quantities the paper plots; shared by
// chung_ooi_oblique_test.cpp (a few points) and chung_ooi_sweep_test.cpp (the whole sweeps and
// the CSV tables of validation/md/chung_ooi/plot.py).
//
// Frames (those of the Kratos benchmark scripts, so that signs are as published): the wall is
// z = 0 with normal +z.
//   test 4  v = |v| (0, sin θ, −cos θ), |v| = 3.9 m/s, θ from the normal. Plotted: e_t = v'_y/v_y,
//           ω'_x (negative: the sphere spins up rolling towards +y), and the rebound angle of
//           the contact point, atan((v'_y + ω'_x R)/v'_z).
//   test 5  v = (0, V_st, −V_n), V_n = 5 m/s, no spin, abscissa V_st/(μ V_n). Plotted (the file
//           test5_recoil.dat): R ω'_x/(μ V_n), which saturates at −2.5 (1 + e) = −5 in gross
//           sliding — the normalised spin after impact, not the recoil of the contact point.
//   test 6  v = (0, 0, −V_n), V_n = 0.2 m/s, ω = (0, −V_st/R, 0) so that the contact point moves
//           at V_st along +x; abscissa x = 3.5 μ (1 + e) V_n / V_st, plotted β = −V'_st/V_st with
//           V'_st = v'_x − ω'_y R.
// The rolling sense of the spin (ω_r > 0 rolls the sphere the way its contact point slides):
// −ω_x in tests 4–5, ω_y in test 6; friction raises it by μ A_e / I in gross sliding.
#include "laws/hertz_impact.hpp"
#include "tests/solvers/md/chung_ooi_support.hpp"

#include <cmath>
#include <numbers>
#include <string>

namespace grains::chung_ooi {

struct ObliqueResult {
    Impact<3> impact; // md's measurements (empty for the reference ODE)
    double mass = 0.0, inertia = 0.0, radius = 0.0, friction = 0.0, restitution = 0.0;
    double normal_speed = 0.0;           // V_n before (m/s)
    double abscissa = 0.0;               // the swept quantity, as the paper plots it
    double tangential_impulse = 0.0;     // m (v_t − v'_t) along the initial slip direction
    double spin_change = 0.0;            // change of the rolling-sense spin (rad/s)
    double normal_restitution = 0.0;     // −v'_z / v_z
    double tangential_restitution = 0.0; // v'_t / v_t (test 4)
    double published_spin = 0.0;         // ω'_x (test 4, rad/s)
    double rebound_angle = 0.0;          // test 4 (degrees)
    double published_quantity = 0.0;     // test 5: R ω'_x/(μ V_n); test 6: β
};

inline double radians(double degrees) {
    return degrees * std::numbers::pi / 180.0;
}

// The physical constants of a result, from the scene.
inline ObliqueResult constants(const Scene<3>& scene, double normal_speed, double abscissa) {
    ObliqueResult o;
    o.mass = scene.grains.mass[0];
    o.inertia = scene.grains.inertia[0];
    o.radius = 0.5 * scene.grains.diameter[0];
    o.friction = scene.law.friction;
    o.restitution = scene.law.restitution;
    o.normal_speed = normal_speed;
    o.abscissa = abscissa;
    return o;
}

// Departures from md's tangential model, for the ODE only (the docs' "what it would take").
struct TangentialVariant {
    double stiffness_scale = 1.0; // k_t = scale × 8 G* √R*
    double damping = 0.0;         // γ_t of PlanarImpactModel::tangential_damping
};

// EDEM's tangential dashpot coefficient for restitution e: 2 √(5/6) |ln e| / √(ln²e + π²).
inline double edem_tangential_damping(double e) {
    const double l = std::log(e);
    return 2.0 * std::sqrt(5.0 / 6.0) * -l / std::sqrt(l * l + std::numbers::pi * std::numbers::pi);
}

// The planar ODE of md's model (or of a variant) for the scene's sphere, normal approach speed
// vn, tangential velocity vt and rolling-sense spin w.
inline PlanarImpactResult reference_impact(const Scene<3>& scene, double vn, double vt, double w,
                                           const TangentialVariant& variant = {}) {
    PlanarImpactModel p = planar_model(scene);
    p.tangential_stiffness *= variant.stiffness_scale;
    p.tangential_damping = variant.damping;
    const double e_star = p.normal_stiffness / (4.0 / 3.0 * std::sqrt(p.radius));
    const double duration = hertz_impact::duration(p.mass, p.radius, e_star, vn);
    return integrate_planar_impact(p, vn, vt, w, duration);
}

// ---- test 4: Al oxide sphere on an Al alloy wall, |v| = 3.9 m/s at an incident angle θ ----

inline Vec<3> test4_velocity(double angle) {
    return 3.9 * Vec<3>(0.0, std::sin(radians(angle)), -std::cos(radians(angle)));
}

inline void test4_plotted(ObliqueResult& o, const Vec<3>& v0, double vy, double vz, double wx) {
    o.tangential_impulse = o.mass * (v0.y() - vy);
    o.spin_change = -wx;
    o.normal_restitution = vz / -v0.z();
    o.tangential_restitution = vy / v0.y();
    o.published_spin = wx;
    o.rebound_angle = std::atan((vy + wx * o.radius) / vz) * 180.0 / std::numbers::pi;
}

inline ObliqueResult test4_impact(double angle) {
    const Vec<3> v0 = test4_velocity(angle);
    const Scene<3> scene = load("test4_al_oxide", {"grain.0.velocity=" + vector3(v0)});
    ObliqueResult o = constants(scene, -v0.z(), angle);
    // The scene's duration covers its own 45°; grazing angles approach more slowly.
    o.impact = measure_impact(scene, 20 * scene.duration);
    const Vec<3>& v = o.impact.velocity[0];
    test4_plotted(o, v0, v.y(), v.z(), o.impact.spin[0].x());
    return o;
}

inline ObliqueResult test4_reference(double angle) {
    const Vec<3> v0 = test4_velocity(angle);
    const Scene<3> scene = load("test4_al_oxide", {"grain.0.velocity=" + vector3(v0)});
    ObliqueResult o = constants(scene, -v0.z(), angle);
    const PlanarImpactResult r = reference_impact(scene, -v0.z(), v0.y(), 0.0);
    test4_plotted(o, v0, r.tangential_velocity, -r.normal_velocity, -r.spin);
    return o;
}

// ---- test 5: R = 10 µm sphere on a rigid wall, V_n = 5 m/s, V_st = x μ V_n ----

inline constexpr double test5_normal_speed = 5.0;

inline Scene<3> test5_scene(const std::string& material, double x, Vec<3>& v0) {
    const Scene<3> base = load("test5_" + material);
    v0 = Vec<3>(0.0, x * base.law.friction * test5_normal_speed, -test5_normal_speed);
    return load("test5_" + material, {"grain.0.velocity=" + vector3(v0)});
}

inline void test5_plotted(ObliqueResult& o, const Vec<3>& v0, double vy, double vz, double wx) {
    o.tangential_impulse = o.mass * (v0.y() - vy);
    o.spin_change = -wx;
    o.normal_restitution = vz / -v0.z();
    o.published_quantity = o.radius * wx / (o.friction * o.normal_speed);
}

inline ObliqueResult test5_impact(const std::string& material, double x) {
    Vec<3> v0;
    const Scene<3> scene = test5_scene(material, x, v0);
    ObliqueResult o = constants(scene, test5_normal_speed, x);
    o.impact = measure_impact(scene, scene.duration);
    const Vec<3>& v = o.impact.velocity[0];
    test5_plotted(o, v0, v.y(), v.z(), o.impact.spin[0].x());
    return o;
}

inline ObliqueResult test5_reference(const std::string& material, double x,
                                     const TangentialVariant& variant = {}) {
    Vec<3> v0;
    const Scene<3> scene = test5_scene(material, x, v0);
    ObliqueResult o = constants(scene, test5_normal_speed, x);
    const PlanarImpactResult r = reference_impact(scene, test5_normal_speed, v0.y(), 0.0, variant);
    test5_plotted(o, v0, r.tangential_velocity, -r.normal_velocity, -r.spin);
    return o;
}

// ---- test 6: spinning R = 0.1 m sphere dropped on a rigid wall, V_n = 0.2 m/s ----

inline constexpr double test6_normal_speed = 0.2;

inline Scene<3> test6_scene(const std::string& material, double x, double& contact_speed) {
    const Scene<3> base = load("test6_" + material);
    contact_speed = 3.5 * base.law.friction * (1 + base.law.restitution) * test6_normal_speed / x;
    const double radius = 0.5 * base.grains.diameter[0];
    return load("test6_" + material,
                {"grain.0.angular_velocity=" + vector3(Vec<3>(0, -contact_speed / radius, 0))});
}

inline void test6_plotted(ObliqueResult& o, double contact_speed, double w0, double vx, double vz,
                          double wy) {
    o.tangential_impulse = o.mass * (0.0 - vx);
    o.spin_change = wy - w0;
    o.normal_restitution = vz / o.normal_speed;
    o.published_quantity = -(vx - wy * o.radius) / contact_speed;
}

inline ObliqueResult test6_impact(const std::string& material, double x) {
    double vst = 0.0;
    const Scene<3> scene = test6_scene(material, x, vst);
    ObliqueResult o = constants(scene, test6_normal_speed, x);
    o.impact = measure_impact(scene, scene.duration);
    const Vec<3>& v = o.impact.velocity[0];
    test6_plotted(o, vst, scene.initial.angular_velocity[0].y(), v.x(), v.z(),
                  o.impact.spin[0].y());
    return o;
}

inline ObliqueResult test6_reference(const std::string& material, double x,
                                     const TangentialVariant& variant = {}) {
    double vst = 0.0;
    const Scene<3> scene = test6_scene(material, x, vst);
    ObliqueResult o = constants(scene, test6_normal_speed, x);
    const double w0 = scene.initial.angular_velocity[0].y();
    const PlanarImpactResult r = reference_impact(scene, test6_normal_speed, 0.0, w0, variant);
    test6_plotted(o, vst, w0, r.tangential_velocity, -r.normal_velocity, r.spin);
    return o;
}

// ---- a disk with the linear law on a wall, in gross sliding (not a Chung & Ooi case) ----

// d = 10 mm, ρ = 2500 kg/m², k_n = 10¹⁰ N/m (h_max/R ≈ 10⁻³), μ = 0.3, v = (10, −1) m/s:
// V_st/(μ V_n) = 33, far beyond the disk's gross-sliding bound 3 (1 + e).
inline Scene<2> disk_on_wall_scene(double restitution) {
    const std::string text = "dimension = 2\n"
                             "duration = 50.0e-6\n"
                             "[law]\n"
                             "normal = \"linear\"\n"
                             "kn = 1.0e10\n"
                             "friction = 0.3\n"
                             "restitution = " +
                             number(restitution) +
                             "\n"
                             "[[grain]]\n"
                             "position = [0.0, 0.005002]\n"
                             "velocity = [10.0, -1.0]\n"
                             "diameter = 0.01\n"
                             "density = 2500.0\n"
                             "[[wall]]\n"
                             "point = [0.0, 0.0]\n"
                             "normal = [0.0, 1.0]\n"
                             "[md]\n"
                             "timestep_fraction = 0.005\n";
    return std::get<Scene<2>>(read_scene_text(text, "disk_on_wall"));
}

} // namespace grains::chung_ooi
