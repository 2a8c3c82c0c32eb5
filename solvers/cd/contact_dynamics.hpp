#pragma once
// cd: Moreau–Jean contact dynamics of rigid grains, `--method cd` (PHYSICS.md §2,
// docs/theory/cd.md). Sources: J. J. Moreau, Eur. J. Mech. A/Solids 13 (1994) 93; M. Jean,
// CMAME 177 (1999) 235; V. Acary & B. Brogliato, "Numerical methods for nonsmooth dynamical
// systems" (Springer 2008), ch. 10.
//
// One step of length Δt from t_k (θ-scheme at the velocity level):
//   1. free velocities  v_free = v_k + Δt g (free grains; fixed grains keep their velocity);
//   2. contacts: every candidate of the Verlet list whose gap, predicted to the end of the step
//      with the θ-weighted free motion, g + Δt u_N((1−θ) v_k + θ v_free), is ≤ 0 is active; so is
//      a cohesive contact whose gap is below D_0 (its constant attraction F_0 Δt enters the free
//      velocities, and the Signorini–Coulomb law holds for r_N + F_0 Δt);
//   3. the frictional contact problem of the active contacts (BodyProblem: Signorini–Coulomb on
//      Newton's formal velocities U = (u⁺ + e u⁻)/(1 + e), e_N normal and e_T tangential) is
//      split into the connected components of the contact graph (walls do not join them) and
//      each component is solved by nsgs or apgd (solver.hpp), in parallel over components,
//      from the percussions of the previous step (warm start by contact identity);
//   4. v_{k+1} = v_free + M⁻¹ Hᵀ r;  x_{k+1} = x_k + Δt ((1 − θ) v_k + θ v_{k+1}) (spins and
//      orientations alike).
// The driven boundary is part of the problem (body_problem.hpp, docs/theory/cd.md "Driven
// boundaries"): a rigid body's force axes and a load-controlled wall's normal respond to the
// step's percussions implicitly, v⁺ = v_free + C Σ P (LoadResponse's split), and move by the same
// θ-scheme; imposed axes move by their program exactly (the contacts see the step's mean
// velocity). A body with a force axis, or a load-controlled wall, joins all its contacts into one
// component; a body of imposed motion joins none, like a wall.
// A moving periodic cell (core/cell.hpp; docs/theory/cd.md, "Periodic cell") enters through its
// images: the velocity jump J of body j's image adds F_c J to the constant term of contact c and
// to the relative velocities of the activation test; the cell advances after each step, and a
// stress axis takes the rate of a step from the normal stress of the previous steps, filtered
// exponentially over `[cd] stress_filter_time` (explicit; docs/theory/boundaries.md, "Choosing
// η in cd").
// Energy (docs/theory/cd.md, "Energy balance"): each step adds −P·ū (ū the contact's relative
// velocity at the mean of the step's end velocities) to the dissipated energy, the work of walls,
// fixed grains, bodies and the cell's images on the free grains to the boundary work, and the
// θ-scheme's work of gravity, (θ − ½) Δt m g·Δv, to the numerical dissipation.
// Contact forces and the loads on walls and bodies are reported as output-interval means: the
// impulse F_cᵀ r_c each contact exchanged over the steps of the interval, divided by the time
// stepped (docs/theory/cd.md, "Reported forces"); a contact that left the Verlet list within the
// interval keeps its impulse in the frame. A step whose solver stops at max_iterations is
// counted (series unconverged_steps, worst_residual) and reported at the end, or stops the run with
// `[cd] fail_on_max_iterations = true`.
// Continuation (Method::restore): the history holds the candidates of the Verlet list in their
// order with the percussions of the last step (the warm start), the list's reference positions,
// the normal displacement of load-controlled walls beyond their program, the cell's stress of the
// last step and its filtered value, the cumulated energies, the step count and length, and the
// run's solver statistics; with the frame's state
// that is everything a step reads, so the continued run takes the same steps bit for bit.
#include "core/boundary_motion.hpp"
#include "core/contact_components.hpp"
#include "core/method.hpp"
#include "core/verlet_list.hpp"
#include "solvers/cd/apgd.hpp"
#include "solvers/cd/body_problem.hpp"
#include "solvers/cd/solver.hpp"

#include <vector>

namespace grains {

template <int D>
class ContactDynamics final : public Method<D> {
  public:
    explicit ContactDynamics(const Scene<D>& scene);

    std::string name() const override { return "cd"; }
    std::vector<std::string> ignored_inputs() const override { return ignored_; }
    std::vector<std::string> series_names() const override;
    void start(State<D>& state) override;
    void history(const State<D>& state, MethodHistory& out) const override;
    void restore(State<D>& state, const MethodHistory& history) override;
    void advance(State<D>& state, double until) override;
    void series_values(std::span<double> out) const override;
    void contacts(const State<D>& state, FrameContacts<D>& out) const override;
    std::uint64_t steps() const override { return step_; }
    std::vector<std::string> warnings() const override;

    double timestep() const { return dt_; }
    const cd::SolverStats& last_solve() const { return last_; }
    // The solver of the steps that follow (a run's is `[cd] solver`): with a copy of the method
    // and its state, two solvers can be compared on the very same step problem, warm start
    // included.
    void set_solver(cd::SolverKind kind) { settings_.kind = kind; }

  private:
    void step(State<D>& state, double time);
    void set_step(double dt);
    void free_boundary(const State<D>& state, double time);
    void assemble(const State<D>& state);
    void solve();
    void move_boundary(State<D>& state, double time, double& max2);
    void boundary_loads(State<D>& state);
    void rebuild(State<D>& state);
    bool contact_force(std::size_t c, Vec<D>& force) const;
    bool contact_percussion(std::size_t c, Vec<D>& percussion) const;
    void accumulate(std::size_t c, const Vec<D>& percussion);
    // The interval's sums (contact impulses, wall and body-grain loads) sized to the current
    // lists and zeroed.
    void size_interval_sums(const State<D>& state);
    void depart_contacts(std::span<const ContactKey> old_keys);
    void reset_interval();
    Vec<D> cell_normal_stress(const State<D>& state) const;
    // The step's energies: the contacts' dissipation, the boundary's work on the free grains and
    // the numerical dissipation of θ, from the velocities at t_k (state) and t_{k+1} (problem_).
    void step_energies(const State<D>& state);
    // Kinetic and gravitational energy of the free grains (the common series' definition).
    void set_mechanical_energy(const State<D>& state);
    void dump_fclib() const;

    const Scene<D>& scene_;
    // dt_ is the step being taken: the nominal one (dividing the output interval,
    // core/step_grid.hpp), or over a last output interval shorter than the others the equal
    // steps that land on its end.
    double nominal_dt_, dt_, theta_;
    std::string timestep_notice_; // [cd] timestep lowered to divide the output interval
    cd::SolverSettings settings_;
    double cohesion_percussion_ = 0.0; // F_0 Δt
    double cohesion_range_ = 0.0;      // D_0
    std::vector<std::string> ignored_;

    VerletList<D> list_;
    std::vector<Vec<D>> positions_;        // scratch for rebuilds
    std::vector<Vec<D>> percussion_;       // (candidates) r of the last step, local frame
    std::vector<std::int32_t> active_;     // (candidates) problem index, or −1
    std::vector<std::uint32_t> candidate_; // (active) candidate index
    cd::BodyProblem<D> problem_;
    std::vector<Vec<D>> r_; // (active) percussions being solved
    std::vector<std::uint32_t> component_first_, component_contacts_;
    std::vector<cd::ApgdWorkspace<D>> workspaces_; // one per thread

    // The driven boundary. node_[i] is the problem body a contact on grain i acts on: i itself,
    // the slot n + s of its body (a body with a force axis), or no_body (a body of imposed
    // motion: the contact is wall-like); wall_node_[w] likewise for a wall.
    BoundaryMotion<D> boundary_;
    std::vector<std::uint32_t> node_;      // (n)
    std::vector<std::uint32_t> wall_node_; // (walls)
    std::vector<std::uint32_t> body_node_; // (bodies) its slot n + s, or no_body
    std::vector<std::uint8_t> in_body_;    // (n) 1: a grain of a rigid body
    std::vector<std::uint8_t> body_moves_; // (bodies) 1: has a force axis (a slot)
    std::vector<std::uint8_t> wall_moves_; // (walls) 1: load-controlled (a slot)
    std::vector<Vec<D>> slot_velocity_;    // (slots) velocity at t_k
    std::vector<double> wall_shift_;       // (walls) normal displacement of a load-controlled
                                           // wall beyond its imposed motion
    std::vector<Vec<D>> grain_force_;      // (n) scratch of the body loads
    std::vector<Spin<D>> grain_torque_;    // (n)
    std::vector<std::uint8_t> mask_;       // (candidates) scratch: active
    ContactComponents components_;

    // The output interval's impulses (global frame, exerted by grain i on body j): per candidate
    // that took part in a step (active or cohesive), carried across rebuilds; the contacts that
    // left the list within the interval, by key, with their last normal and gap; per wall, and per
    // grain of a rigid body (force and torque about its centre). Divided by the time stepped,
    // interval_time_, at the frame.
    std::vector<Vec<D>> impulse_;          // (candidates)
    std::vector<std::uint8_t> engaged_;    // (candidates) 1: in a step's problem, or cohesive
    std::vector<ContactKey> departed_key_; // (departed)
    std::vector<Vec<D>> departed_impulse_; // (departed)
    std::vector<Vec<D>> departed_normal_;  // (departed)
    std::vector<double> departed_gap_;     // (departed)
    std::vector<ContactKey> old_keys_;     // scratch: the keys before a rebuild,
    std::vector<Vec<D>> old_normal_;       // with the normals and gaps of their last step
    std::vector<double> old_gap_;
    std::vector<std::uint8_t> survives_;         // scratch: (old candidates) kept by a rebuild
    std::vector<Vec<D>> wall_impulse_;           // (walls)
    std::vector<Vec<D>> grain_impulse_;          // (n) grains of rigid bodies
    std::vector<Spin<D>> grain_angular_impulse_; // (n)
    double interval_time_ = 0.0;

    std::uint64_t step_ = 0;
    double max_displacement2_ = 0.0;
    Vec<D> cell_stress_ = Vec<D>::Zero(); // σ_aa measured over the last step (stress axes)
    // The stress the drive follows: σ̄ ← σ̄ + α (σ − σ̄) after each step, α = Δt/(τ + Δt).
    Vec<D> drive_stress_ = Vec<D>::Zero();
    double stress_filter_time_ = 0.0; // τ
    // Energies cumulated over the run, and K + E_g of the free grains at the last frame.
    double dissipated_ = 0.0, numerical_dissipation_ = 0.0, boundary_work_ = 0.0;
    double mechanical_ = 0.0;
    // Statistics of the output interval, and of the run.
    cd::SolverStats last_;
    std::uint64_t interval_iterations_ = 0;
    int interval_max_iterations_ = 0;
    double interval_worst_residual_ = 0.0;
    std::uint64_t interval_unconverged_ = 0;
    std::uint64_t unconverged_steps_ = 0;
    double worst_residual_ = 0.0;
};

extern template class ContactDynamics<2>;
extern template class ContactDynamics<3>;

} // namespace grains
