#pragma once
// What md derives from a scene once, before running: the contact law's constants, the time step
// and the Verlet skin (docs/theory/md.md gives the equations).
//
// Time step. τ_c is the shortest binary collision time among the pair kinds the scene can have
// (two of its lightest free grains; its lightest free grain on a wall or a fixed grain):
//   linear law: τ_c = π [k_n/m* − (α_N/2m*)²]^{−1/2} (PHYSICS.md §1), or π √(m*/k_n) when the
//               dashpot is critical (e_N = 0);
//   Hertz law:  τ_c = 2.943 δ_max / v at the reference approach speed v (laws/hertz_impact.hpp):
//               [md] reference_speed, else twice the largest initial grain speed, else
//               √(|g| d_max), else 1 (the scene's unit of speed) — a grain at rest under no
//               gravity has nothing to collide with.
// `timestep = 0` gives dt = timestep_fraction · τ_c (1/50 by default); a requested timestep above
// τ_c/10 is refused unless `allow_large_timestep = true`. Either is then lowered, if need be, to
// the largest step that divides the output interval (core/step_grid.hpp), so that md's frames fall
// on the output instants of every method; a given step that had to be lowered is reported
// (timestep_notice).
#include "core/scene.hpp"
#include "laws/hertz_mindlin.hpp"

#include <string>
#include <vector>

namespace grains {

template <int D>
struct MdModel {
    NormalLaw law = NormalLaw::linear;
    double timestep = 0.0; // dt (time), dividing the output interval
    std::uint64_t steps_per_interval = 0;
    std::string timestep_notice; // a given timestep lowered to divide the output interval
    double collision_time = 0.0; // τ_c of the shortest pair kind (time)
    std::string shortest_pair;   // which pair kind gives τ_c
    double skin = 0.0;           // Verlet skin (length)

    // Linear law: F_N = k_n h + α_N ḣ with α_N = ζ · 2√(m* k_n) per pair.
    double kn = 0.0;            // (force/length)
    double kt = 0.0;            // (force/length)
    double damping_ratio = 0.0; // ζ from e_N

    // Hertz law: F_N = k h^{3/2} + c √(m* k) h^{1/4} ḣ, k = (4/3) E* √R*; Mindlin k_t = 8 G* √(R*
    // h).
    double hertz_damping = 0.0; // c from e_N (laws/hertz_damping.hpp)
    hertz_mindlin::Material grain_material;
    std::vector<hertz_mindlin::Material> wall_material; // (walls)

    double friction = 0.0; // μ
    double cohesion = 0.0; // γ (2D), F^C = −γ √(d* h)

    std::vector<std::string> ignored; // inputs md does not use, for the user
};

// Derives the model; throws SceneError naming the key when the scene lacks what md needs.
template <int D>
MdModel<D> make_md_model(const Scene<D>& scene);

// The line `grains check` prints for md (or why md cannot run the scene).
template <int D>
std::string describe_md_timestep(const Scene<D>& scene);

extern template MdModel<2> make_md_model<2>(const Scene<2>&);
extern template MdModel<3> make_md_model<3>(const Scene<3>&);
extern template std::string describe_md_timestep<2>(const Scene<2>&);
extern template std::string describe_md_timestep<3>(const Scene<3>&);

} // namespace grains
