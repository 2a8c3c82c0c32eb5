// EdEngine under Lees–Edwards shear (docs/theory/ed.md, "Lees–Edwards shear"): the crossing
// of the gradient face and the shear sums of the stress. The sliding rows' stencil is in
// ed_cell_grid.cpp, its use in the prediction and the collision with a sliding image in
// ed_event_loop.cpp.
#include "solvers/ed/ed_engine.hpp"

#include <cmath>

namespace grains::ed {

template <int D>
void EdEngine<D>::cross_gradient_face(std::uint32_t i, int period) {
    // The grain becomes its image across the gradient axis (core/cell.hpp, Cell::wrap):
    // x_1 −= k L_1, x_0 −= k Δ(now) wrapped along the flow axis, v_0 −= k γ̇ L_1, the image
    // counters as Cell::wrap counts them (n_0 −= k w for Δ's wraps). Its physical trajectory is
    // unchanged, so its partners' predictions stay valid (no counter change), and so do its
    // peculiar velocity and the shear sums; its lab kinetic energy changes by
    // m (v_0 δv_0 + δv_0²/2), work of the cell (as in md).
    Flight<D>& f = flight_[i];
    std::int64_t wraps = 0;
    const double delta = shear_offset(now_, wraps);
    f.x[1] -= period * period_[1];
    // On the face to round-off: kept inside the cell, so that the state reports the grain
    // with the velocity it now has (a hair outside, synchronise would wrap it back and undo
    // the jump).
    if (f.x[1] < scene_.box.lower[1]) {
        f.x[1] = scene_.box.lower[1];
    } else if (f.x[1] >= scene_.box.upper[1]) {
        f.x[1] = std::nextafter(scene_.box.upper[1], scene_.box.lower[1]);
    }
    image_[i][1] += period;
    f.x[0] -= period * delta;
    image_[i][0] -= static_cast<std::int32_t>(period * wraps);
    const double lower = scene_.box.lower[0];
    double k = std::floor((f.x[0] - lower) * inverse_period_[0]);
    f.x[0] -= k * period_[0];
    if (f.x[0] >= scene_.box.upper[0]) {
        f.x[0] -= period_[0];
        k += 1.0;
    } else if (f.x[0] < lower) {
        f.x[0] += period_[0];
        k -= 1.0;
    }
    image_[i][0] += static_cast<std::int32_t>(k);
    const double dv = -period * shear_speed_;
    integrate_kinetic(now_);
    const double m = mass_[i];
    const double gain = m * (f.v[0] * dv + 0.5 * dv * dv);
    kinetic_ += gain;
    momentum_[0] += m * dv;
    boundary_work_ += gain;
    f.v[0] += dv;
    grid_.move_to(i, grid_.with_coordinate_of(grid_.cell(i), 0, f.x[0]));
}

template <int D>
void EdEngine<D>::integrate_shear(double t) {
    // K_p(τ) = K_p − γ̇ A τ + γ̇² B τ²/2, A(τ) = A − γ̇ B τ (free flight, no gravity).
    peculiar_integral_ = peculiar_kinetic_integral(t);
    shear_integral_ = shear_kinetic_integral(t);
    const double tau = t - shear_time_;
    const double g = shear_rate_;
    peculiar_ += -g * shear_moment_ * tau + 0.5 * g * g * vertical_ * tau * tau;
    shear_moment_ -= g * vertical_ * tau;
    shear_time_ = t;
}

template <int D>
std::array<double, 3> EdEngine<D>::shear_terms(std::uint32_t i) const {
    const Flight<D>& f = flight_[i];
    const double m = mass_[i];
    Vec<D> dv = f.v;
    dv[0] -= shear_rate_ * (f.x[1] - gradient_centre_);
    return {0.5 * m * dv.squaredNorm(), m * dv[0] * dv[1], m * dv[1] * dv[1]};
}

template <int D>
void EdEngine<D>::add_shear_terms(std::uint32_t i, double sign) {
    const std::array<double, 3> terms = shear_terms(i);
    peculiar_ += sign * terms[0];
    shear_moment_ += sign * terms[1];
    vertical_ += sign * terms[2];
}

template void EdEngine<2>::cross_gradient_face(std::uint32_t, int);
template void EdEngine<2>::integrate_shear(double);
template std::array<double, 3> EdEngine<2>::shear_terms(std::uint32_t) const;
template void EdEngine<2>::add_shear_terms(std::uint32_t, double);
template void EdEngine<3>::cross_gradient_face(std::uint32_t, int);
template void EdEngine<3>::integrate_shear(double);
template std::array<double, 3> EdEngine<3>::shear_terms(std::uint32_t) const;
template void EdEngine<3>::add_shear_terms(std::uint32_t, double);

} // namespace grains::ed
