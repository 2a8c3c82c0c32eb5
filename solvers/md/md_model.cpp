#include "solvers/md/md_model.hpp"

#include "core/errors.hpp"
#include "core/number_text.hpp"
#include "core/step_grid.hpp"
#include "laws/hertz_damping.hpp"
#include "laws/hertz_impact.hpp"
#include "laws/linear_dashpot.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

namespace grains {

namespace {

[[noreturn]] void refuse(const std::string& why) {
    throw SceneError("md: " + why);
}

// Lightest free grain mass and its diameter; smallest radius of a free grain.
struct FreeGrains {
    std::size_t count = 0;
    double m_min = std::numeric_limits<double>::infinity();
    double r_min = std::numeric_limits<double>::infinity();
    double d_max = 0.0;
    double d_mean = 0.0;
    bool any_fixed = false;
};

template <int D>
FreeGrains free_grains(const Scene<D>& scene) {
    FreeGrains f;
    double sum = 0.0;
    for (std::size_t i = 0; i < scene.grain_count(); ++i) {
        const double d = scene.grains.diameter[i];
        sum += d;
        f.d_max = std::max(f.d_max, d);
        if (scene.grains.fixed[i]) {
            f.any_fixed = true;
            continue;
        }
        ++f.count;
        f.m_min = std::min(f.m_min, scene.grains.mass[i]);
        f.r_min = std::min(f.r_min, d / 2);
    }
    f.d_mean = scene.grain_count() > 0 ? sum / static_cast<double>(scene.grain_count()) : 1.0;
    return f;
}

template <int D>
double reference_speed(const Scene<D>& scene, const FreeGrains& free) {
    if (scene.md.reference_speed > 0.0) {
        return scene.md.reference_speed;
    }
    double v_max = 0.0;
    for (std::size_t i = 0; i < scene.grain_count(); ++i) {
        v_max = std::max(v_max, scene.initial.velocity[i].norm());
    }
    for (const Wall<D>& w : scene.walls) {
        v_max = std::max(v_max, w.velocity.norm());
    }
    if (v_max > 0.0) {
        return 2.0 * v_max;
    }
    const double g_norm = scene.gravity.norm();
    if (g_norm > 0.0) {
        return std::sqrt(g_norm * free.d_max);
    }
    return 1.0;
}

} // namespace

template <int D>
MdModel<D> make_md_model(const Scene<D>& scene) {
    MdModel<D> model;
    const LawParameters& law = scene.law;
    model.law = law.normal;
    model.friction = law.friction;
    model.cohesion = law.cohesion;
    if (law.tangential_restitution != 0.0) {
        model.ignored.push_back("[law] tangential_restitution: md's tangential law is the spring "
                                "and Coulomb slider");
    }
    // md's cohesion is the soft-contact model F = −γ √(d h) of `cohesion` (disks only, the
    // reader refuses it in 3D); F_0 and D_0 are cd's attraction of rigid grains.
    if (law.cohesion_force > 0.0 || law.cohesion_range > 0.0) {
        model.ignored.push_back("[law] cohesion_force, cohesion_range: cd's attraction of rigid "
                                "grains; md's cohesion is [law] cohesion (γ, 2D)");
    }
    const FreeGrains free = free_grains(scene);
    model.skin = scene.md.skin >= 0.0 ? scene.md.skin : default_skin(scene);

    // Pair kinds: two lightest free grains (m* = m/2, R* = r/2), or the lightest on a boundary
    // (wall or fixed grain: m* = m, R* = r for a wall, r/2 for an equal fixed grain).
    struct Kind {
        std::string name;
        double m_star;
        double r_star;
        bool wall;
    };
    std::vector<Kind> kinds;
    if (free.count >= 2) {
        kinds.push_back({"two lightest grains", free.m_min / 2, free.r_min / 2, false});
    }
    if (free.count >= 1 && (!scene.walls.empty() || free.any_fixed)) {
        // A wall is flat (R* = r); a fixed grain at least as large as the free one (R* = r/2).
        const bool walls = !scene.walls.empty();
        kinds.push_back({"lightest grain on a wall or fixed grain", free.m_min,
                         walls ? free.r_min : free.r_min / 2, walls});
    }
    if (kinds.empty() && free.count == 1) {
        kinds.push_back({"single grain", free.m_min, free.r_min, false});
    }

    double tau = std::numeric_limits<double>::infinity();
    if (law.normal == NormalLaw::linear) {
        if (!law.has_kn()) {
            refuse("[law] kn is required by the linear law");
        }
        model.kn = law.kn;
        model.kt = law.tangential_stiffness();
        model.damping_ratio = linear_dashpot::damping_ratio(law.restitution);
        for (const Kind& k : kinds) {
            const double alpha =
                model.damping_ratio * linear_dashpot::critical_damping(k.m_star, model.kn);
            double t = linear_dashpot::collision_duration(k.m_star, model.kn, alpha);
            if (!std::isfinite(t)) {
                t = std::numbers::pi * std::sqrt(k.m_star / model.kn); // critical: undamped τ
            }
            if (t < tau) {
                tau = t;
                model.shortest_pair = k.name;
            }
        }
    } else {
        if (!(law.youngs_modulus > 0.0)) {
            refuse("[law] youngs_modulus is required by the Hertz law");
        }
        if (law.restitution < hertz_damping::min_restitution) {
            refuse("[law] restitution = " + six_digits(law.restitution) +
                   ": the Hertz dashpot reaches e_N >= 0.01 only (a viscous force cannot stop "
                   "a contact for good)");
        }
        model.hertz_damping = hertz_damping::coefficient(law.restitution);
        model.grain_material = {law.youngs_modulus, law.poisson_ratio, false};
        for (const Wall<D>& w : scene.walls) {
            hertz_mindlin::Material m = model.grain_material;
            if (std::isinf(w.youngs_modulus)) {
                m.rigid = true;
            } else if (w.youngs_modulus > 0.0) {
                m.youngs_modulus = w.youngs_modulus;
            }
            if (w.poisson_ratio > 0.0) {
                m.poisson_ratio = w.poisson_ratio;
            }
            model.wall_material.push_back(m);
        }
        const double v = reference_speed(scene, free);
        for (const Kind& k : kinds) {
            double e_star =
                hertz_mindlin::effective_modulus(model.grain_material, model.grain_material);
            for (const hertz_mindlin::Material& m : model.wall_material) {
                if (k.wall) {
                    e_star =
                        std::max(e_star, hertz_mindlin::effective_modulus(model.grain_material, m));
                }
            }
            const double t = hertz_impact::duration(k.m_star, k.r_star, e_star, v);
            if (t < tau) {
                tau = t;
                model.shortest_pair = k.name + " at " + six_digits(v);
            }
        }
    }
    if (kinds.empty()) {
        tau = 1.0; // no free grain: nothing moves, any step is exact
        model.shortest_pair = "no free grains";
    }
    model.collision_time = tau;
    // Masses and stiffnesses each in range can still give τ_c = 0 (m*/k_n underflows, e.g. a
    // density of 1e-307 with kn = 1e300) or ∞: no step can be taken from it.
    if (!(tau > 0.0) || !std::isfinite(tau)) {
        const std::string stiffness =
            law.normal == NormalLaw::linear
                ? "[law] kn = " + six_digits(law.kn)
                : "[law] youngs_modulus = " + six_digits(law.youngs_modulus);
        refuse("τ_c = " + six_digits(tau) + " (" + model.shortest_pair +
               "): the grains' masses (lightest " + six_digits(free.m_min) + ") and " + stiffness +
               " give no finite collision time");
    }
    if (scene.md.timestep > 0.0) {
        model.timestep = scene.md.timestep;
        if (model.timestep > tau / 10 && !scene.md.allow_large_timestep) {
            refuse("[md] timestep = " + six_digits(model.timestep) + " exceeds τ_c/10 = " +
                   six_digits(tau / 10) + " (τ_c = " + six_digits(tau) + ", " +
                   model.shortest_pair + "); set [md] allow_large_timestep = true to run anyway");
        }
    } else {
        model.timestep = scene.md.timestep_fraction * tau;
    }
    const StepChoice grid = step_dividing(scene.output_interval, model.timestep);
    if (grid.adjusted && scene.md.timestep > 0.0) {
        model.timestep_notice =
            "[md] timestep = " + six_digits(model.timestep) +
            " does not divide output_interval = " + six_digits(scene.output_interval) +
            ": md steps by " + six_digits(grid.timestep) + " (" +
            std::to_string(grid.steps_per_interval) +
            " steps an interval), so that its frames fall on the output "
            "instants";
    }
    model.timestep = grid.timestep;
    model.steps_per_interval = grid.steps_per_interval;
    return model;
}

template <int D>
std::string describe_md_timestep(const Scene<D>& scene) {
    try {
        const MdModel<D> m = make_md_model(scene);
        const bool given = scene.md.timestep > 0.0;
        return six_digits(m.timestep) +
               (given ? (m.timestep_notice.empty() ? " (given)" : " (given, lowered)")
                      : " (automatic)") +
               " = τ_c / " + six_digits(m.collision_time / m.timestep) +
               ", τ_c = " + six_digits(m.collision_time) + " (" + m.shortest_pair + "), " +
               std::to_string(m.steps_per_interval) + " steps an output interval";
    } catch (const SceneError& e) {
        return std::string("cannot run: ") + e.what();
    }
}

template MdModel<2> make_md_model<2>(const Scene<2>&);
template MdModel<3> make_md_model<3>(const Scene<3>&);
template std::string describe_md_timestep<2>(const Scene<2>&);
template std::string describe_md_timestep<3>(const Scene<3>&);

} // namespace grains
