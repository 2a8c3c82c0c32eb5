#include "solvers/ed/ed_model.hpp"

#include "core/errors.hpp"
#include "core/initial_overlaps.hpp"
#include "core/number_text.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace grains {

namespace {

template <int D>
std::vector<std::string> ignored_inputs(const Scene<D>& scene) {
    std::vector<std::string> ignored;
    const LawParameters& law = scene.law;
    const std::string rigid = ": ed's grains are rigid (the limit κ → ∞)";
    if (law.normal == NormalLaw::hertz) {
        ignored.push_back("[law] normal = \"hertz\", youngs_modulus, poisson_ratio" + rigid);
    } else if (law.has_kn()) {
        ignored.push_back("[law] kn, kt" + rigid);
    }
    // ed's collisions are instantaneous binary impacts: no force acts between grains apart,
    // so neither cohesion model has a place in it.
    if (law.cohesion > 0.0) {
        ignored.push_back("[law] cohesion: ed's collisions are between cohesionless grains");
    }
    if (law.cohesion_force > 0.0 || law.cohesion_range > 0.0) {
        ignored.push_back("[law] cohesion_force, cohesion_range: ed's collisions are between "
                          "cohesionless grains");
    }
    for (const Wall<D>& w : scene.walls) {
        if (w.youngs_modulus != 0.0 || w.poisson_ratio >= 0.0) {
            ignored.push_back("[[wall]] youngs_modulus, poisson_ratio" + rigid);
            break;
        }
    }
    return ignored;
}

} // namespace

template <int D>
EdModel<D> make_ed_model(const Scene<D>& scene) {
    EdModel<D> model;
    const LawParameters& law = scene.law;
    model.law = {law.restitution, law.tangential_restitution, law.friction};
    model.ignored = ignored_inputs(scene);
    const std::size_t n = scene.grain_count();
    if (n > 0) {
        const InitialOverlaps overlaps = find_initial_overlaps(scene);
        if (overlaps.count > 0) {
            throw SceneError("ed: " + describe_overlaps(scene, overlaps) +
                             "; rigid grains cannot start overlapping (md accepts overlaps with "
                             "[md] allow_initial_overlap = true)");
        }
    }

    // Sizes, speeds, volume.
    double d_min = std::numeric_limits<double>::infinity(), d_max = 0.0, volume = 0.0;
    double v2 = 0.0, v_boundary = 0.0;
    std::size_t free = 0;
    for (std::size_t i = 0; i < n; ++i) {
        const double d = scene.grains.diameter[i];
        d_max = std::max(d_max, d);
        d_min = std::min(d_min, d);
        volume += grain_volume<D>(d);
        const double speed2 = scene.initial.velocity[i].squaredNorm();
        if (scene.grains.fixed[i]) {
            v_boundary = std::max(v_boundary, std::sqrt(speed2));
        } else if (scene.boundary_grain(i)) {
            continue; // a body's grain: its speeds are the body's, below
        } else {
            v2 += speed2;
            ++free;
        }
    }
    for (const Wall<D>& w : scene.walls) {
        v_boundary = std::max(v_boundary, w.velocity.norm());
    }
    for (const Body<D>& b : scene.bodies) {
        // The largest speed of an imposed program is at one of its points (linear between).
        v_boundary = std::max(v_boundary, b.velocity.constant.norm());
        for (const Vec<D>& v : b.velocity.value) {
            v_boundary = std::max(v_boundary, v.norm());
        }
    }
    if (n == 0) {
        d_min = d_max = 1.0;
    }
    model.d_min = d_min;
    model.d_max = d_max;
    double box_volume = std::numeric_limits<double>::quiet_NaN();
    double extent = 0.0; // the largest coordinate magnitude, for the round-off tolerance
    if (scene.box.defined) {
        box_volume = 1.0;
        for (int a = 0; a < D; ++a) {
            box_volume *= scene.box.upper[a] - scene.box.lower[a];
            extent = std::max({extent, std::abs(scene.box.upper[a]), std::abs(scene.box.lower[a])});
        }
    }
    for (std::size_t i = 0; i < n; ++i) {
        extent = std::max(extent, scene.initial.position[i].cwiseAbs().maxCoeff());
    }
    model.solid_fraction = volume / box_volume;
    // Round-off of a collision: relative to the grains (10⁻⁹ d_min, as core/initial_overlaps)
    // and to the coordinates' own rounding (a few hundred ulp of the largest coordinate).
    model.overlap_tolerance = 1e-9 * d_min + 1e-13 * extent;

    // Neighbours.
    const bool gravity = scene.gravity.squaredNorm() > 0.0;
    const bool sheared = scene.cell.defined && scene.cell.shear_rate != 0.0;
    switch (scene.ed.neighbours) {
    case EdNeighbours::cells:
        model.lists = false;
        model.neighbours_why = "cell lists ([ed] neighbours = \"cells\")";
        break;
    case EdNeighbours::lists:
        if (sheared) {
            // A list entry keeps one image at a fixed shift; under Lees–Edwards shear the images
            // across the gradient axis slide past at γ̇ L_1, so a list would be stale within
            // skin / (γ̇ L_1): the cells follow the sliding rows instead (docs/theory/ed.md,
            // "Lees–Edwards shear").
            throw SceneError("ed: [ed] neighbours = \"lists\" with a Lees–Edwards shear "
                             "([cell] shear_rate): ed follows the sliding images with cell "
                             "lists only; use neighbours = \"cells\" or \"auto\"");
        }
        model.lists = true;
        model.neighbours_why = "neighbour lists ([ed] neighbours = \"lists\")";
        break;
    case EdNeighbours::automatic:
        if (sheared) {
            model.lists = false;
            model.neighbours_why = "cell lists (automatic: Lees–Edwards shear)";
        } else if (gravity) {
            model.lists = false;
            model.neighbours_why = "cell lists (automatic: gravity)";
        } else if (model.solid_fraction >= lists_solid_fraction(D)) {
            model.lists = true;
            model.neighbours_why =
                "neighbour lists (automatic: φ = " + six_digits(model.solid_fraction) + " ≥ " +
                six_digits(lists_solid_fraction(D)) + ")";
        } else {
            model.lists = false;
            model.neighbours_why = "cell lists (automatic: " +
                                   (std::isnan(model.solid_fraction)
                                        ? std::string("no box")
                                        : "φ = " + six_digits(model.solid_fraction) + " < " +
                                              six_digits(lists_solid_fraction(D))) +
                                   ")";
        }
        break;
    }
    double skin = scene.ed.skin > 0.0 ? scene.ed.skin : skin_fraction * d_max;
    for (int a = 0; a < D; ++a) {
        if (scene.box.defined && scene.box.periodic[a]) {
            // A grain must meet images of shift −1, 0, +1 only: d_max + skin ≤ L_a (0.99 keeps
            // the cells' own slack inside).
            const double L = scene.box.upper[a] - scene.box.lower[a];
            skin = std::min(skin, 0.99 * L - d_max);
        }
    }
    model.skin = skin;

    // TC model and collapse bounds.
    model.tc = scene.ed.tc;
    if (scene.ed.max_collision_rate > 0.0) {
        model.max_collision_rate = scene.ed.max_collision_rate;
        model.rate_origin = "given";
    } else {
        const double v_rms = free > 0 ? std::sqrt(v2 / static_cast<double>(free)) : 0.0;
        double v = std::max({v_rms, v_boundary, std::sqrt(scene.gravity.norm() * d_max)});
        if (!(v > 0.0)) {
            v = 1.0;
        }
        model.max_collision_rate = 1e4 * v / d_min;
        model.rate_origin = "automatic: 10⁴ v/d_min, v = " + six_digits(v);
        if (model.tc > 0.0 && model.max_collision_rate < 100.0 / model.tc) {
            model.max_collision_rate = 100.0 / model.tc;
            model.rate_origin = "automatic: 100/t_c";
        }
    }
    if (scene.ed.max_events_per_interval > 0) {
        model.max_events_per_interval =
            static_cast<std::uint64_t>(scene.ed.max_events_per_interval);
    } else {
        const double events = 1e7 + 10.0 * model.max_collision_rate * static_cast<double>(free) *
                                        scene.output_interval;
        model.max_events_per_interval = events < 1.8e19 ? static_cast<std::uint64_t>(events)
                                                        : std::numeric_limits<std::uint64_t>::max();
    }
    model.frame_collisions = static_cast<std::size_t>(scene.ed.frame_collisions);
    // Events between renumberings: renumber_every × n, saturated (2⁴⁰ × 2²⁷ overflows).
    const auto every = static_cast<std::uint64_t>(scene.ed.renumber_every);
    const auto grains = static_cast<std::uint64_t>(scene.grain_count());
    model.renumber_interval =
        grains > 0 && every > std::numeric_limits<std::uint64_t>::max() / grains
            ? std::numeric_limits<std::uint64_t>::max()
            : every * grains;
    return model;
}

template <int D>
std::string describe_ed_timestep(const Scene<D>& scene) {
    try {
        const EdModel<D> m = make_ed_model(scene);
        std::string line = "none: event-driven (exact collision times), ";
        line += m.tc > 0.0 ? "TC model t_c = " + six_digits(m.tc)
                           : std::string("TC model off (tc = 0)");
        line += ", " + m.neighbours_why;
        if (m.lists) {
            line += ", skin " + six_digits(m.skin);
        }
        return line;
    } catch (const SceneError& e) {
        return std::string("cannot run: ") + e.what();
    }
}

template EdModel<2> make_ed_model<2>(const Scene<2>&);
template EdModel<3> make_ed_model<3>(const Scene<3>&);
template std::string describe_ed_timestep<2>(const Scene<2>&);
template std::string describe_ed_timestep<3>(const Scene<3>&);

} // namespace grains
