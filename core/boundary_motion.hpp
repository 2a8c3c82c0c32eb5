#pragma once
// The driven boundary of a run: where walls and bodies are and how fast they move, what load
// the grains put on them, and the series that report it. Every method (md, cd, ed, free) builds
// one from its scene and calls it; the laws themselves are core/boundary.hpp's (imposed motion:
// Wall::point_at, VelocityProgram; response to a load: LoadResponse), the integration of a
// force-controlled axis is the method's (leapfrog in md, implicit in cd, exact flight in ed:
// docs/theory/boundaries.md).
//
// Bodies translate: the arm of grain i in body b, r_i = x_i(0) − c_b(0) (c_b the centroid of
// its grains' centres in the scene), is constant, and the torque T_b = Σ r_i × F_i + τ_i is
// reported, not applied. For a body that spans a periodic axis (a rough wall), the torque about
// the normal of its plane depends on where the scene puts its grains: it is not a physical
// quantity there.
#include "core/scene.hpp"
#include "core/state.hpp"

#include <cstdint>
#include <span>
#include <string>
#include <vector>

namespace grains {

template <int D>
class BoundaryMotion {
  public:
    explicit BoundaryMotion(const Scene<D>& scene);

    // t = 0, called once by each method's start(): sizes the boundary arrays of `state` from the
    // scene, puts the cell in place (adding the mean flow to the free grains' velocities when
    // [cell] initial_mean_flow asks for it, hence once), puts walls and bodies at their
    // start (wall points, velocities: imposed ones at t = 0, the given initial velocity on
    // massive axes, F_ext/g_p on servo axes, loads zero), and gives the grains of each body the
    // body's velocity and no spin.
    void start(State<D>& state) const;
    // A run continued from a frame (Method::restore: `from`, or the start of a stage, whose
    // scene this is) whose drive may differ from the one that brought the boundary there: the
    // imposed motion of walls and bodies continues from where the frame left them (their
    // imposed points and displacements are re-anchored at the frame's time, x(t) = x_frame +
    // D(t) − D(t_frame) in effect), and the cell takes the scene's shear rate and its strain
    // rates L̇ = ε̇ L(0) on strain-rate axes (the [cell] law L(t) = L(0)(1 + ε̇ t), L(0) the
    // scene's cell), while stress axes keep the rate they had and follow their new target from
    // the next step on. With the same drive as before every anchor is an exact zero, so a
    // continuation keeps its bits.
    void resume(State<D>& state);

    std::size_t bodies() const { return body_first_.size() - 1; }
    bool any_load_control() const { return any_load_control_; }
    // The grains of body b, ascending.
    std::span<const std::uint32_t> grains_of(std::size_t b) const {
        return {body_grains_.data() + body_first_[b], body_first_[b + 1] - body_first_[b]};
    }
    const Vec<D>& arm(std::size_t grain) const { return arm_[grain]; }

    // The imposed parts at time t: a wall's point and velocity (the normal part of a
    // load-controlled wall left out), and a body's displacement and velocity on its velocity
    // axes (force axes left at zero).
    Vec<D> imposed_wall_point(std::size_t w, double t) const;
    Vec<D> imposed_wall_velocity(std::size_t w) const;
    Vec<D> imposed_body_displacement(std::size_t b, double t) const;
    Vec<D> imposed_body_velocity(std::size_t b, double t) const;

    // Body loads from the per-grain contact forces and torques (gravity apart): F_b = Σ F_i,
    // T_b = Σ r_i × F_i + τ_i, summed in grain order (the same bits for any thread count).
    void body_loads(std::span<const Vec<D>> grain_force, std::span<const Spin<D>> grain_torque,
                    State<D>& state) const;

    // The periodic cell (core/cell.hpp). set_stress_rates: on stress axes, the length rate of
    // the next step L̇_a = L_a (σ_aa − σ_a*)/η (bounded by max_strain_rate L_a), given the
    // measured normal stresses σ_aa (compression positive), which the cell keeps for its series;
    // strain-rate axes keep L̇ = ε̇ L(0). advance_cell: over a step of dt, L ← L + L̇ dt about the
    // centre, and Δ += γ̇ L̄_1 dt (L̄_1 the mean of L_1 over the step) wrapped into
    // [−L_0/2, L_0/2) with its wraps counted.
    void set_stress_rates(Cell<D>& cell, const Vec<D>& normal_stress) const;
    void advance_cell(Cell<D>& cell, double dt) const;
    const CellDrive<D>& cell_drive() const { return scene_.cell; }

    // Series of the boundary, in this order: per wall w, wall_w_displacement ((p − p₀)·n),
    // wall_w_load (N = −F·n, compression positive), wall_w_force_x… ; per body b,
    // body_b_displacement_x…, body_b_velocity_x…, body_b_force_x…, body_b_torque (2D) or
    // body_b_torque_x… (3D); with a [cell], cell_length_x…, cell_strain_rate_x…, cell_stress_x…
    // (the normal stresses the drive saw) and cell_shear_displacement (Δ_total).
    std::vector<std::string> series_names() const;
    void series_values(const State<D>& state, std::span<double> out) const;

  private:
    const Scene<D>& scene_;
    std::vector<Vec<D>> wall_anchor_;       // (walls) added to the imposed point; zero from t = 0
    std::vector<Vec<D>> body_anchor_;       // (bodies) added to the imposed displacement
    std::vector<std::uint32_t> body_first_; // (bodies + 1)
    std::vector<std::uint32_t> body_grains_;
    std::vector<Vec<D>> arm_; // (n) zero for grains outside bodies
    bool any_load_control_ = false;
};

// The series names of the boundary of a scene (BoundaryMotion::series_names without building
// one).
template <int D>
std::vector<std::string> boundary_series_names(const Scene<D>& scene);

extern template class BoundaryMotion<2>;
extern template class BoundaryMotion<3>;
extern template std::vector<std::string> boundary_series_names<2>(const Scene<2>&);
extern template std::vector<std::string> boundary_series_names<3>(const Scene<3>&);

} // namespace grains
