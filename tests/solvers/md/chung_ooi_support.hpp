#pragma once
// Measurement of one md impact for the Chung & Ooi (2011) benchmarks (validation/md/chung_ooi/
// README.md): a sphere on a wall (grain 0 and wall 0) or two spheres (grains 0 and 1), driven
// step by step through the whole contact.
//
// At every step k (t_k = k Δt) after the drift and the force evaluation:
//   h_k     the overlap, from the positions (R − (x − p)·n for the wall, R_0 + R_1 − |x_1 − x_0|
//           for two spheres); the contact starts and ends at the zero crossings of h, found by
//           linear interpolation between the two steps around each (the force, hence ḧ,
//           vanishes at h = 0, so the interpolation error is o(Δt²) per crossing);
//   F_N,k   the normal component of the contact force md reports (force · normal);
//   F_e,k   = k_n h_k^{3/2}, the elastic normal force (k_n = (4/3) E* √R*, laws/hertz_mindlin.hpp)
//           that Coulomb's bound uses (PHYSICS.md §1); k_n h_k for the linear law.
// Velocity Verlet applies each evaluated force for Δt in total (half a kick on each side of the
// drift), so Σ_k F_k Δt is exactly the momentum the contact transfers: the impulses below are
// those sums, J_N = Σ F_N,k Δt and J_e = Σ F_e,k Δt, and A_e = Σ (R_0 − h_k/2) F_e,k Δt is the
// moment about grain 0's centre that μ F_e would give with md's lever arm a = R − h/2.
// Velocities and spins are read once the contact has opened again (the step with h ≤ 0 carries
// no force, so they are the post-impact free-flight values).
#include "core/frame_contacts.hpp"
#include "core/scene_reader.hpp"
#include "laws/hertz_damping.hpp"
#include "laws/hertz_mindlin.hpp"
#include "solvers/md/molecular_dynamics.hpp"
#include "tests/solvers/md/chung_ooi_reference.hpp"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace grains::chung_ooi {

inline std::filesystem::path scene_path(const std::string& name) {
    return std::filesystem::path(GRAINS_SOURCE_DIR) / "validation" / "md" / "chung_ooi" /
           (name + ".toml");
}

// A number as TOML reads it back exactly.
inline std::string number(double x) {
    char buffer[40];
    std::snprintf(buffer, sizeof buffer, "%.17g", x);
    return buffer;
}
inline std::string vector3(const Vec<3>& v) {
    return "[" + number(v.x()) + ", " + number(v.y()) + ", " + number(v.z()) + "]";
}

// Reads validation/md/chung_ooi/<name>.toml with `--set`-style overrides.
inline Scene<3> load(const std::string& name, const std::vector<std::string>& overrides = {}) {
    return std::get<Scene<3>>(read_scene_file(scene_path(name), overrides));
}

template <int D>
struct Impact {
    double timestep = 0.0;        // Δt (s)
    double start = 0.0;           // first zero crossing of h (s)
    double end = 0.0;             // second zero crossing of h (s)
    double peak_force = 0.0;      // max_k F_N,k (N)
    double max_overlap = 0.0;     // max_k h_k (m)
    double normal_impulse = 0.0;  // J_N = Σ F_N,k Δt (N s)
    double elastic_impulse = 0.0; // J_e = Σ k_n h_k^{3/2} Δt (N s)
    double elastic_moment = 0.0;  // A_e = Σ (R_0 − h_k/2) k_n h_k^{3/2} Δt (N m s)
    double energy_change = 0.0;   // change of md's energy_balance series over the run (J)
    int contact_steps = 0;        // steps with h > 0
    int sliding_steps = 0;        // of them, steps where md reports the contact sliding
    std::vector<Vec<D>> velocity; // after the impact, per grain
    std::vector<Spin<D>> spin;    // after the impact, per grain

    double duration() const { return end - start; }
    bool gross_sliding() const { return contact_steps > 0 && sliding_steps == contact_steps; }
};

// Overlap of the impact's pair: grain 0 with grain 1, or grain 0 with wall 0.
template <int D>
double pair_overlap(const Scene<D>& scene, const State<D>& s) {
    const double r0 = 0.5 * scene.grains.diameter[0];
    if (scene.grain_count() >= 2) {
        return r0 + 0.5 * scene.grains.diameter[1] - (s.position[1] - s.position[0]).norm();
    }
    return r0 - (s.position[0] - s.wall_point[0]).dot(scene.walls[0].normal);
}

// k_n = (4/3) E* √R* and k_t = 8 G* √R* of the pair, from the scene's materials (a wall of
// youngs_modulus = inf is rigid: 1/E = 0; a wall without material is of the grains' material).
template <int D>
hertz_mindlin::PairStiffness pair_stiffness(const Scene<D>& scene) {
    const hertz_mindlin::Material grain{scene.law.youngs_modulus, scene.law.poisson_ratio, false};
    const double r0 = 0.5 * scene.grains.diameter[0];
    if (scene.grain_count() >= 2) {
        const double r1 = 0.5 * scene.grains.diameter[1];
        return hertz_mindlin::pair_stiffness(grain, grain, r0 * r1 / (r0 + r1));
    }
    const Wall<D>& w = scene.walls[0];
    hertz_mindlin::Material wall = grain;
    if (std::isinf(w.youngs_modulus)) {
        wall.rigid = true;
    } else if (w.youngs_modulus > 0.0) {
        wall.youngs_modulus = w.youngs_modulus;
    }
    if (w.poisson_ratio > 0.0) {
        wall.poisson_ratio = w.poisson_ratio;
    }
    return hertz_mindlin::pair_stiffness(grain, wall, r0);
}

// hertz_damping::coefficient, remembered: each call integrates the dimensionless impact a few
// dozen times, and the sweeps ask for the same e at every point.
inline double damping_coefficient(double restitution) {
    static std::vector<std::pair<double, double>> known;
    for (const auto& [e, c] : known) {
        if (e == restitution) {
            return c;
        }
    }
    known.emplace_back(restitution, hertz_damping::coefficient(restitution));
    return known.back().second;
}

// The planar model of chung_ooi_reference.hpp for grain 0 of a sphere-on-wall scene, its
// stiffnesses written out from Johnson (1985, §4.2, §7.2) rather than taken from md's law:
// 1/E* = Σ (1 − ν²)/E, 1/G* = Σ (2 − ν)/G with G = E/(2(1 + ν)) (a rigid wall adds 0),
// k_n = (4/3) E* √R, k_t = 8 G* √R.
inline PlanarImpactModel planar_model(const Scene<3>& scene) {
    const double e1 = scene.law.youngs_modulus, nu1 = scene.law.poisson_ratio;
    double compliance = (1 - nu1 * nu1) / e1;
    double shear_compliance = (2 - nu1) * 2 * (1 + nu1) / e1;
    const Wall<3>& w = scene.walls[0];
    if (!std::isinf(w.youngs_modulus)) {
        const double e2 = w.youngs_modulus > 0.0 ? w.youngs_modulus : e1;
        const double nu2 = w.poisson_ratio > 0.0 ? w.poisson_ratio : nu1;
        compliance += (1 - nu2 * nu2) / e2;
        shear_compliance += (2 - nu2) * 2 * (1 + nu2) / e2;
    }
    const double r = 0.5 * scene.grains.diameter[0];
    return {scene.grains.mass[0],
            scene.grains.inertia[0],
            r,
            4.0 / 3.0 / compliance * std::sqrt(r),
            8.0 / shear_compliance * std::sqrt(r),
            damping_coefficient(scene.law.restitution),
            scene.law.friction};
}

// Runs md on the scene until the pair has touched and separated again; throws if that takes
// longer than max_time.
template <int D>
Impact<D> measure_impact(const Scene<D>& scene, double max_time) {
    MolecularDynamics<D> md(scene);
    State<D> s = scene.initial;
    md.start(s);
    Impact<D> r;
    const double dt = md.model().timestep;
    r.timestep = dt;
    const bool hertz = scene.law.normal == NormalLaw::hertz;
    const double kn = hertz ? pair_stiffness(scene).normal : scene.law.kn;
    const double r0 = 0.5 * scene.grains.diameter[0];
    // The other body: grain 1, or wall 0 (numbered n + 0 after the n grains).
    const auto body =
        static_cast<std::uint32_t>(scene.grain_count() >= 2 ? 1 : scene.grain_count());
    std::vector<double> series(md.series_names().size());
    md.series_values(series);
    const double balance0 = series[3];

    FrameContacts<D> frame;
    double h_prev = pair_overlap(scene, s);
    bool touched = h_prev > 0.0;
    if (touched) {
        throw std::runtime_error("chung_ooi: the pair overlaps at t = 0");
    }
    for (std::uint64_t k = 1;; ++k) {
        const double t = static_cast<double>(k) * dt;
        if (t > max_time) {
            throw std::runtime_error("chung_ooi: no complete impact within the time allowed");
        }
        md.advance(s, t);
        const double h = pair_overlap(scene, s);
        if (h > 0.0) {
            if (!touched) {
                r.start = t - dt + dt * (-h_prev) / (h - h_prev);
                touched = true;
            }
            md.contacts(s, frame);
            double fn = 0.0;
            bool found = false, sliding = false;
            for (std::size_t c = 0; c < frame.size(); ++c) {
                if (frame.i[c] == 0 && frame.j[c] == body) {
                    fn = frame.force[c].dot(frame.normal[c]);
                    sliding = frame.status[c] == static_cast<std::uint8_t>(ContactStatus::sliding);
                    found = true;
                }
            }
            if (!found) {
                throw std::runtime_error("chung_ooi: md reports no contact at a positive overlap");
            }
            const double fe = hertz ? kn * h * std::sqrt(h) : kn * h;
            r.peak_force = std::max(r.peak_force, fn);
            r.max_overlap = std::max(r.max_overlap, h);
            r.normal_impulse += fn * dt;
            r.elastic_impulse += fe * dt;
            r.elastic_moment += (r0 - 0.5 * h) * fe * dt;
            ++r.contact_steps;
            r.sliding_steps += sliding ? 1 : 0;
        } else if (touched) {
            r.end = t - dt + dt * h_prev / (h_prev - h);
            break;
        }
        h_prev = h;
    }
    md.series_values(series);
    r.energy_change = series[3] - balance0;
    r.velocity = s.velocity;
    r.spin = s.angular_velocity;
    return r;
}

} // namespace grains::chung_ooi
