#pragma once
// Scene<D>: the immutable description of a problem (MuJoCo's mjModel, Drake's System): grains,
// walls, box, gravity, contact law, run length, outputs and the settings of each method. Built
// by the scene-file reader (core/scene_reader.hpp) or from C++ code, then validated once by
// validate(); every method takes it as `const Scene<D>&`.
#include "core/boundary.hpp"
#include "core/space.hpp"
#include "core/state.hpp"

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace grains {

enum class NormalLaw { linear, hertz };

// The [law] table. Parameters a method does not use are ignored by it (and reported as such):
// cd and ed ignore stiffnesses (rigid limit), md turns restitution into a viscous damping.
struct LawParameters {
    NormalLaw normal = NormalLaw::linear;
    double kn = 0.0;             // normal stiffness K_N (force/length), linear law; 0 = unset
    double kt = -1.0;            // tangential stiffness K_T; < 0 = unset, defaults to kn/2
    double youngs_modulus = 0.0; // E (pressure), Hertz law; 0 = unset
    double poisson_ratio = 0.3;  // ν, Hertz–Mindlin
    double friction = 0.0;       // Coulomb coefficient μ
    double restitution = 1.0;    // normal restitution e_N
    double tangential_restitution = 0.0; // tangential restitution e_T (cd, ed)
    double cohesion = 0.0;               // γ of the 2D cohesion model F^C = −γ √(d* h) (md)
    double cohesion_force = 0.0;         // F_0, attraction of rigid grains (cd)
    double cohesion_range = 0.0;         // D_0, its range: surfaces closer than D_0 (cd)

    bool has_kn() const { return kn > 0.0; }
    double tangential_stiffness() const { return kt >= 0.0 ? kt : kn / 2.0; }
};

// Method tables. Each method reads its own; keys are documented in docs/scene-file.md.
struct FreeSettings {};

struct MdSettings {
    double timestep = 0.0;              // 0 = automatic: timestep_fraction · τ_c
    double timestep_fraction = 0.02;    // of the shortest collision time τ_c (1/50)
    bool allow_large_timestep = false;  // accept a timestep above τ_c / 10
    bool allow_initial_overlap = false; // accept grains overlapping at t = 0
    double skin = -1.0;                 // Verlet skin (length); < 0: 0.1 × mean diameter
    double reference_speed = 0.0;       // Hertz τ_c is taken at this approach speed; 0: derived
};

struct CdSettings {
    double timestep = 0.0;        // fixed step; required by cd
    double theta = 0.5;           // θ of the position update x += Δt((1−θ)v⁻ + θ v⁺)
    std::string solver = "nsgs";  // "nsgs" | "apgd"
    double tolerance = 1e-10;     // on the Siconos-normalised natural-map residual
    int max_iterations = 10000;   // per step
    int residual_interval = 1;    // iterations between residual checks
    double over_relaxation = 1.0; // nsgs ω
    bool fail_on_max_iterations = false; // a step that does not converge stops the run
    bool apgd_coulomb_correction = true; // apgd: fixed point on the de Saxcé term
    double detection_distance = -1.0;    // candidate skin (length); < 0: 0.1 × mean diameter
    double initial_overlap = 1e-3;       // accepted at t = 0, as a fraction of the smaller diameter
    double stress_filter_time = -1.0;    // τ of the cell drive's stress filter; < 0: 50 Δt
    std::string fclib_dump;              // write one step's problem to this FCLib file
    std::int64_t fclib_dump_step = -1;   // which step (≥ 1); −1: none
};

// How ed finds the grains an event may involve (docs/theory/ed.md, "Neighbours").
enum class EdNeighbours { automatic, cells, lists };

struct EdSettings {
    EdNeighbours neighbours = EdNeighbours::automatic; // cell lists, neighbour lists, or chosen
    double skin = -1.0;              // neighbour-list skin (length); < 0: automatic
    double tc = 0.0;                 // TC model: a collision within tc of a grain's previous
                                     // one is elastic (time); 0: off
    double max_collision_rate = 0.0; // collapse bound, collisions per grain per unit time;
                                     // 0: automatic
    std::int64_t max_events_per_interval = 0; // watchdog on events per output interval; 0: auto
    std::int64_t frame_collisions = 100000;   // collisions of an interval kept for its frame
    std::int64_t renumber_every = 50;         // events per grain between renumberings of the grains
                                              // along a space-filling curve; 0: never
};

// The [measure] table: how the measurements of every output instant are taken
// (core/measurements.hpp, docs/theory/measurements.md).
struct MeasureSettings {
    int axis = -1;                // gradient axis of the region and the profiles; −1: automatic
    double excluded_layers = 0.0; // mean diameters left out of the region next to each bounding
                                  // surface (walls, rough walls, a free surface)
    double layer_thickness = 0.0; // thickness of the profiles' layers at t = 0; 0: no profiles
    std::int64_t profile_every = 100; // steps between the profile samples averaged over an output
                                      // interval (md); 0: the output instant alone
    int min_contacts = 0;             // rattler criterion k; 0: 2 with friction, D + 1 without
    double force_threshold = 1e-6;    // force-bearing: |F·n| above this fraction of the mean
    double mobilisation_tolerance = 1e-3; // at the Coulomb limit: |F_T| ≥ (1 − tol) μ F_N
};

// Grain properties that do not change during a run: structure of arrays by grain index.
struct GrainProperties {
    std::vector<double> diameter;    // (n)
    std::vector<double> density;     // (n) mass per unit area in 2D, per unit volume in 3D
    std::vector<double> mass;        // (n) derived: grain_mass<D>(d, ρ)
    std::vector<double> inertia;     // (n) derived: grain_inertia<D>(m, d)
    std::vector<std::uint8_t> fixed; // (n) 1: motion imposed: it keeps its velocity and spin
                                     // whatever acts on it (a grain of a rigid body is not
                                     // "fixed"; see `body`)
    std::vector<std::int32_t> body;  // (n) the rigid body the grain belongs to, or −1

    std::size_t size() const { return diameter.size(); }
};

// What one [[generate]] table of the scene file made (core/scene_generators.hpp): grains
// first … first + count − 1, and for a random assembly or a lattice filling a region their
// solid fraction in it (NaN otherwise); a rough wall's grains form rigid body `body`.
struct GeneratedGrains {
    std::string kind; // "random", "lattice", "rough_wall"
    std::size_t first = 0;
    std::size_t count = 0;
    double solid_fraction = 0.0;
    std::int32_t body = -1;
};

template <int D>
struct Scene;

// A `[[stage]]` table (docs/scene-file.md): from the output instant `start` on, the run goes on
// under `scene`, the scene file read with the overrides of this stage and of every stage before
// it; the state carries over.
template <int D>
struct SceneStage {
    double start = 0.0;                    // the output instant t_k the stage begins at
    std::size_t instant = 0;               // its k
    std::vector<std::string> set;          // its overrides, `--set` syntax
    std::shared_ptr<const Scene<D>> scene; // null in a stage's own scene
};

template <int D>
struct Scene {
    static constexpr int dimension = D;

    // Run
    double duration = 0.0;        // simulated time
    double output_interval = 0.0; // between frames and series rows
    std::uint64_t seed = 1;       // every random choice derives from it
    Vec<D> gravity = Vec<D>::Zero();

    // Bodies and boundary
    GrainProperties grains;
    State<D> initial; // t = 0 positions, velocities, orientations, spins
    std::vector<Wall<D>> walls;
    std::vector<Body<D>> bodies; // rigid bodies of glued grains (rough walls)
    Box<D> box;                  // the box, or the periodic cell at t = 0 ([cell] sets it)
    CellDrive<D> cell;           // how a [cell] is driven (defined: every axis periodic)
    std::vector<GeneratedGrains> generated; // by the scene file's [[generate]] tables

    // Interaction and methods
    LawParameters law;
    FreeSettings free;
    MdSettings md;
    CdSettings cd;
    EdSettings ed;
    MeasureSettings measure;

    // Continuation (`from`, docs/scene-file.md): the run file to continue and its frame
    // (−1: its last), the path resolved against the scene file's directory; empty: none.
    std::string from;
    std::int64_t from_frame = -1;

    // Stages 1, 2, … ([[stage]] tables); this scene is stage 0, from t = 0 to the first start.
    std::vector<SceneStage<D>> stages;

    // Provenance: the scene file's text (stored in every output file) and its name.
    std::string source_name;
    std::string source_text;
    std::vector<std::string> overrides; // --set key=value, applied after the file

    std::size_t grain_count() const { return grains.size(); }
    std::size_t wall_count() const { return walls.size(); }
    std::size_t body_count() const { return grains.size() + walls.size(); }
    std::size_t rigid_body_count() const { return bodies.size(); }
    // A grain that does not respond to contact forces: fixed, or glued in a rigid body (whose
    // motion is the body's).
    bool boundary_grain(std::size_t i) const {
        return grains.fixed[i] != 0 || (!grains.body.empty() && grains.body[i] >= 0);
    }
};

// Adds a grain (C++ scene building); mass and inertia are derived from diameter and density.
template <int D>
void add_grain(Scene<D>& scene, const Vec<D>& position, const Vec<D>& velocity, double diameter,
               double density, const Spin<D>& angular_velocity = zero_spin<D>(),
               const Orientation<D>& orientation = identity_orientation<D>(), bool fixed = false);

// Adds a rigid body (C++ scene building) and returns its index; its grains are those with
// grains.body[i] equal to it.
template <int D>
std::size_t add_body(Scene<D>& scene, const Body<D>& body);

// The number of output instants t_k of a run (core/run_loop.hpp), as a double: +∞ or a count
// beyond any integer type for a tiny interval.
double output_instant_count(double duration, double interval);
// The instant t_k, k < output_instant_count(duration, interval).
double output_instant(std::size_t k, double duration, double interval);

// The default skin of md's and cd's neighbour lists: 0.1 × the mean diameter, capped at half
// the room a periodic axis leaves (L/2 − d_max), since the neighbour search needs
// L > 2 (d_max + skin) on periodic axes.
template <int D>
double default_skin(const Scene<D>& scene);

// Checks the physical ranges and the consistency of a scene built in C++ (the file reader
// checks each key as it reads it, with the key's position in the file). Throws SceneError.
template <int D>
void validate(const Scene<D>& scene);

extern template void add_grain<2>(Scene<2>&, const Vec<2>&, const Vec<2>&, double, double,
                                  const Spin<2>&, const Orientation<2>&, bool);
extern template void add_grain<3>(Scene<3>&, const Vec<3>&, const Vec<3>&, double, double,
                                  const Spin<3>&, const Orientation<3>&, bool);
extern template std::size_t add_body<2>(Scene<2>&, const Body<2>&);
extern template std::size_t add_body<3>(Scene<3>&, const Body<3>&);
extern template double default_skin<2>(const Scene<2>&);
extern template double default_skin<3>(const Scene<3>&);
extern template void validate<2>(const Scene<2>&);
extern template void validate<3>(const Scene<3>&);

} // namespace grains
