#pragma once
// md: soft-contact molecular dynamics (DEM), `--method md` (PHYSICS.md §2, docs/theory/md.md).
//
// Integration: velocity Verlet for translation and rotation, run as its leapfrog form — the two
// half kicks between two force evaluations fused into one —
//     F_k, τ_k ← contacts(x_k, v_{k−1/2}, v̂_k)
//     v_{k+1/2} = v_{k−1/2} + F_k Δt/m,  ω alike,  x_{k+1} = x_k + v_{k+1/2} Δt,
//     q ← exp(ω Δt/2) ⊗ q,  v̂_{k+1} = v_{k+1/2} + F_k Δt/2m,
// second order and symplectic for the conservative part. The state handed back at an output
// instant carries the synchronous velocities v_k = v_{k−1/2} + F_k Δt/2m; the half-step ones
// stay inside the method, so output instants do not change the trajectory's bits. The contacts'
// dashpots see v̂_k (an O(Δt²) estimate of v_k), their springs the half-step velocities (the
// actual displacement). Spheres have isotropic inertia: no gyroscopic term. Fixed grains move
// with their imposed velocity; walls with theirs.
//
// Output instants: the step divides the output interval (md_model.hpp), so every advance takes
// a whole number of steps and ends on the instant the run loop asked for; an interval shorter
// than the others (the last, when the interval does not divide the duration) is covered by equal
// shorter steps, the kick between two steps of different lengths being the sum of their halves.
//
// Orientations: nothing in md's forces depends on them (spheres and disks), and a grain's spin
// changes only when a torque acts on it. Its orientation is therefore integrated lazily, as ed
// does: q is brought up to date, q ← exp(ω K Δt/2) ⊗ q over the K steps since the spin last
// changed (the same rotation as K steps of one Δt, up to round-off), when the spin is about to
// change and at every output instant. In a gas most grains fly free most of the time, and the
// per-step quaternion product was about 15 % of a step.
//
// Contacts: the neighbour search lists the pairs within a Verlet skin s (md.skin); they are the
// edges of the contact network, rebuilt when a grain (or a wall) has moved by more than s/2 since
// the last rebuild, so that no pair can come into contact unseen. The tangential history
// survives rebuilds with the network's contact identity. Pairs of two fixed grains are left out.
// Between rebuilds positions are not wrapped: on periodic axes a grain may lie up to s/2 outside
// the box; position + image ⊙ L is always its unwrapped position.
//
// Threads: every loop runs over grains with OpenMP and writes only that grain's data (the
// contacts' share of grain j is stored per contact and gathered by j): results are bitwise the
// same for any number of threads. On one thread (or below 2048 grains) the evaluation and the
// update of a step run as one pass over the grains (fused_pass), with the same numbers.
//
// Continuation (Method::restore): the history holds what a step reads beyond the state — the
// half-step and end-of-step velocities of grains, walls and bodies, each grain's own share of the
// last evaluation's force and torque, the contacts of the Verlet list in their order with their
// springs, forces, normals, torques, overlaps or dashpot phases and statuses, the list's
// reference positions, the cumulated energies, the step count and the step's halves. Forces are
// not evaluated again on restoring (an evaluation moves the springs): the continued run's next
// update reads the stored ones, so it takes the same steps bit for bit.
//
// Failure: a non-finite force, or a grain that would move by more than its diameter in the next
// step, stops the run (RunFailure naming the step, the time and the grain); the frames written
// so far are kept.
#include "core/boundary_motion.hpp"
#include "core/method.hpp"
#include "core/verlet_list.hpp"
#include "solvers/md/md_forces.hpp"
#include "solvers/md/md_model.hpp"

namespace grains {

template <int D>
class MolecularDynamics final : public Method<D> {
  public:
    explicit MolecularDynamics(const Scene<D>& scene);

    std::string name() const override { return "md"; }
    std::vector<std::string> ignored_inputs() const override { return model_.ignored; }
    std::vector<std::string> series_names() const override;

    void start(State<D>& state) override;
    void history(const State<D>& state, MethodHistory& out) const override;
    void restore(State<D>& state, const MethodHistory& history) override;
    void advance(State<D>& state, double until) override;
    void series_values(std::span<double> out) const override;
    void contacts(const State<D>& state, FrameContacts<D>& out) const override;
    std::uint64_t steps() const override { return step_; }
    std::vector<std::string> warnings() const override;

    const MdModel<D>& model() const { return model_; }
    std::uint64_t rebuilds() const { return list_.rebuilds(); }

  private:
    void rebuild(State<D>& state);
    void move_boundary(State<D>& state, double kick);
    void boundary_loads(State<D>& state);
    void set_contact_parameters(const State<D>& state);
    void evaluate_forces(const State<D>& state, double elapsed);
    // Inlined into the update loop (GCC's heuristics left it a call per grain).
    [[gnu::always_inline]] void total_force(std::size_t i, Vec<D>& force, Spin<D>& torque) const;
    void update(State<D>& state);
    // Inlined into the update loops (a call per grain otherwise: GCC leaves it out of line).
    [[gnu::always_inline]] double update_grain(State<D>& state, std::size_t i, double kick,
                                               std::size_t& bad);
    void fused_pass(State<D>& state);
    void finish_step(State<D>& state, double time);
    template <class Run>
    void with_law(Run& run) const;
    void check_divergence(const State<D>& state, std::size_t bad) const;
    void catch_up_orientation(State<D>& state, std::size_t i);
    void synchronise(State<D>& state);
    // Grain i's position and synchronous velocity at the current step into `state`.
    void synchronous_motion(State<D>& state, std::size_t i) const;
    // A profile sample inside the interval (Method::set_step_sampler): after the step's force
    // evaluation, the grains' positions and velocities into `state`, orientations and the
    // boundary left for synchronise (they do not enter the profiles).
    void sample(State<D>& state);
    void synchronise_boundary(State<D>& state);
    void check_servo(const std::string& what, double gain, double damping, double stiffness);
    double contact_stiffness(std::uint32_t c) const;
    Vec<D> cell_normal_stress(const State<D>& state) const;
    double elastic_energy() const;

    const Scene<D>& scene_;
    MdModel<D> model_;
    VerletList<D> list_;
    BoundaryMotion<D> boundary_;
    MdGrains<D> grains_;
    MdContacts<D> contacts_;
    std::vector<Vec<D>> positions_;   // scratch: positions handed to the list's rebuild
    const State<D>* state_ = nullptr; // the state of the last advance, for series_values
    std::uint64_t step_ = 0;
    // The step being taken: the model's, or over a last output interval shorter than the others
    // the equal steps that land on its end (core/step_grid.hpp).
    double timestep_ = 0.0;
    // Half of the last step taken (0 before the first): the kick after an evaluation is the
    // previous step's half plus the next step's, Δt when the two are equal.
    double previous_half_ = 0.0;
    double max_displacement2_ = 0.0; // of a grain since the last rebuild (squared)
    bool fused_ = false;             // one thread: evaluation and update in one pass a step

    // The driven boundary (core/boundary_motion.hpp), integrated by the same leapfrog as the
    // grains: half-step velocities of walls and bodies, and their end-of-step estimates.
    std::vector<Vec<D>> wall_v_;               // (walls) velocity over the step being taken
    std::vector<Vec<D>> body_v_;               // (bodies) velocity over the step being taken
    std::vector<Vec<D>> body_v_end_;           // (bodies) estimate at the step's end
    std::vector<std::uint32_t> wall_contacts_; // candidates whose second body is a wall
    std::vector<Vec<D>> grain_force_;          // scratch: total contact force of each body grain
    std::vector<Spin<D>> grain_torque_;
    std::string servo_notice_; // a servo gain below its stability bound, seen at an instant
};

extern template class MolecularDynamics<2>;
extern template class MolecularDynamics<3>;

} // namespace grains
