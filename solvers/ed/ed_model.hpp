#pragma once
// What ed derives from a scene once, before running (docs/theory/ed.md gives the reasons and the
// measurements behind every default):
//
//   collision law   e_N = [law] restitution, e_T = [law] tangential_restitution, μ = [law]
//                   friction (Walton's model, solvers/ed/ed_collision.hpp); stiffnesses, the
//                   Hertz parameters and cohesion are ignored (rigid grains, κ → ∞) and listed;
//   neighbours      neighbour lists when the scene is dense and without gravity (φ ≥
//                   lists_solid_fraction(D)), cell lists otherwise; [ed] neighbours forces
//                   either; cell lists always under Lees–Edwards shear (lists refused);
//   skin            of the neighbour lists: [ed] skin, else skin_fraction × the largest
//                   diameter, kept below L_a − d_max on periodic axes (so that a grain meets
//                   images of shift −1, 0, +1 only);
//   TC model        t_c = [ed] tc (0: off);
//   collapse bound  R = [ed] max_collision_rate, else 10⁴ v_s / d_min with v_s the largest of
//                   the r.m.s. speed of the free grains, the speeds of walls and fixed grains and
//                   √(|g| d_max) (1 if all vanish), and at least 100 / t_c with the TC model;
//   watchdog        at most [ed] max_events_per_interval events per output interval, else
//                   10⁷ + 10 R n_free Δt_out;
//   renumbering     every [ed] renumber_every × n events (ed_renumber.cpp), 0: never.
#include "core/scene.hpp"
#include "solvers/ed/ed_collision.hpp"

#include <cstdint>
#include <string>
#include <vector>

namespace grains {

template <int D>
struct EdModel {
    ed::ImpactLaw law; // e_N, e_T, μ

    bool lists = false;             // neighbour lists (true) or cell lists
    std::string neighbours_why;     // one line: why lists or cells
    double solid_fraction = 0.0;    // Σ grain volumes / box volume (NaN without a bounded region)
    double skin = 0.0;              // neighbour-list skin (length), lists only
    double d_max = 0.0;             // largest diameter
    double d_min = 0.0;             // smallest diameter
    double overlap_tolerance = 0.0; // absolute: overlaps below it are round-off (length)

    double tc = 0.0;                 // TC model duration (time); 0: off
    double max_collision_rate = 0.0; // R, collisions per grain per unit time
    std::string rate_origin;         // "given" or how the automatic R was derived
    std::uint64_t max_events_per_interval = 0;
    std::size_t frame_collisions = 0;
    std::uint64_t renumber_interval = 0; // events between renumberings of the grains; 0: never

    std::vector<std::string> ignored; // inputs ed does not use, for the user
};

// Solid fraction at or above which neighbour lists are chosen automatically (no gravity): where
// they became faster than cell lists on elastic monodisperse gases (docs/performance.md, "ed:
// collisions per second": in 3D cells faster at φ = 0.25, even at 0.45, lists 1.5 times faster
// at 0.5; in 2D cells faster up to 0.45, lists 10 % faster at 0.7). 0.44 rather than 0.45: a
// gas built at φ = 0.45 must not fall on either side by round-off.
constexpr double lists_solid_fraction(int dimension) {
    return dimension == 3 ? 0.44 : 0.65;
}
// Automatic skin, as a fraction of the largest diameter: 0.5 was 10–25 % faster than 0.3 and
// than 0.7 or 1 on spheres at φ = 0.45 (Smallenburg's shell of 1.5 σ is the same skin).
inline constexpr double skin_fraction = 0.5;
// Collisions per block of the collapse test: a grain collapses when N_c of its collisions take
// less than N_c / R.
inline constexpr std::uint32_t collapse_block = 1000;

// Derives the model; throws SceneError when ed cannot run the scene (initial overlaps).
template <int D>
EdModel<D> make_ed_model(const Scene<D>& scene);

// The line `grains check` prints for ed.
template <int D>
std::string describe_ed_timestep(const Scene<D>& scene);

extern template EdModel<2> make_ed_model<2>(const Scene<2>&);
extern template EdModel<3> make_ed_model<3>(const Scene<3>&);
extern template std::string describe_ed_timestep<2>(const Scene<2>&);
extern template std::string describe_ed_timestep<3>(const Scene<3>&);

} // namespace grains
