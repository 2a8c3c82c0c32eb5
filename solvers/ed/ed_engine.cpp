// EdEngine: setting up, synchronising, interval sums and failure messages. The event loop and
// the event handlers are in ed_event_loop.cpp.
#include "solvers/ed/ed_engine.hpp"

#include "core/boundary_motion.hpp"
#include "core/errors.hpp"
#include "core/number_text.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

namespace grains::ed {

template <int D>
EdEngine<D>::EdEngine(const Scene<D>& scene, const EdModel<D>& model)
    : scene_(scene), model_(model), n_(scene.grain_count()), gravity_(scene.gravity) {
    if (n_ >= NeighbourLists::max_grains) {
        throw SceneError("ed: at most " + std::to_string(NeighbourLists::max_grains - 1) +
                         " grains");
    }
    for (int a = 0; a < D; ++a) {
        if (scene.box.defined && scene.box.periodic[a]) {
            period_[a] = scene.box.upper[a] - scene.box.lower[a];
            inverse_period_[a] = 1.0 / period_[a];
        }
    }
    for (int code = 0; code < shift_codes<D>; ++code) {
        const std::array<int, D> s = shift_of_code<D>(code);
        for (int a = 0; a < D; ++a) {
            offset_[code][a] = s[a] * period_[a];
        }
    }
    half_skin_ = 0.5 * model.skin * (1.0 - 1e-9); // a hair inside: the shell exit is never late
    cell_sums_ = scene.cell.defined;
    if (cell_sums_) {
        gradient_centre_ = 0.5 * (scene.box.lower[1] + scene.box.upper[1]);
    }
    for (std::size_t i = 0; i < n_; ++i) {
        any_fixed_ = any_fixed_ || scene.boundary_grain(i);
    }
    if (scene.cell.defined && scene.cell.shear_rate != 0.0) {
        // Lees–Edwards shear (docs/theory/ed.md, "Lees–Edwards shear"). Under gravity the shear
        // sums lose their closed form in time (dA/dt gains g terms), and a grain of imposed
        // motion would meet images moving at ±γ̇ L_1 that its program does not know of.
        const std::string why = " with a Lees–Edwards shear ([cell] shear_rate) is not run by ed";
        if (scene.gravity.squaredNorm() > 0.0) {
            throw SceneError("ed: gravity" + why +
                             " (its shear stress and peculiar energy are "
                             "integrated in closed form without it): use md");
        }
        if (any_fixed_ || !scene.walls.empty()) {
            throw SceneError("ed: fixed grains, bodies or walls" + why +
                             " (a sheared cell is a bulk flow; use md for a sheared boundary)");
        }
        sheared_ = true;
        shear_rate_ = scene.cell.shear_rate;
        shear_speed_ = shear_rate_ * period_[1];
    }
    // Servo axes, v = (F_ext + F)/g_p: for hard grains F is a sum of impulses (Dirac pulses), so
    // the servo's velocity would be a sum of Dirac pulses too, a displacement jump per
    // collision of size P/g_p: no flight, and nothing the limit of md's servo tends to
    // (docs/theory/ed.md, "Driven boundaries").
    const std::string servo_why =
        " has no meaning for hard grains: their load is a sum of impulses, so v = (F_ext + F)/g_p "
        "would jump by P/g_p at every collision; give it a mass instead, or run md";
    for (std::size_t w = 0; w < scene.walls.size(); ++w) {
        if (scene.walls[w].load_controlled() && scene.walls[w].servo_gain > 0.0) {
            throw SceneError("ed: [[wall]] " + std::to_string(w) + ": servo_gain (a servo wall)" +
                             servo_why);
        }
    }
    for (std::size_t b = 0; b < scene.bodies.size(); ++b) {
        const Body<D>& body = scene.bodies[b];
        if (!body.any_force_axis()) {
            continue;
        }
        if (body.servo_gain > 0.0) {
            throw SceneError("ed: [[body]] " + std::to_string(b) +
                             ": servo_gain on its force axes (control = \"force\")" + servo_why);
        }
        // Force and velocity axes mixed: the inverse mass diag(1/M, 0) is not diagonal in a
        // contact frame, and Walton's tangential law has no closed form there
        // (docs/theory/ed.md, "Driven boundaries"); smooth collisions need only n·W n.
        bool mixed = false;
        for (AxisControl c : body.control) {
            mixed = mixed || c == AxisControl::velocity;
        }
        const bool rough = scene.law.friction > 0.0 && scene.law.tangential_restitution > -1.0;
        if (mixed && rough) {
            throw SceneError(
                "ed: [[body]] " + std::to_string(b) +
                ": a mass on some axes (control = \"force\") and imposed velocity on "
                "others needs smooth collisions in ed ([law] friction = 0 or "
                "tangential_restitution = -1): its anisotropic inverse mass has no "
                "closed-form rough collision; make every axis a force axis, or run md");
        }
    }
}

template <int D>
void EdEngine<D>::start() {
    const std::size_t n = n_;
    const State<D>& s = scene_.initial;
    const GrainProperties& p = scene_.grains;
    flight_.resize(n);
    counter_.assign(n, 0);
    event_.assign(n, Event{});
    spin_ = s.angular_velocity;
    orientation_ = s.orientation;
    orientation_time_.assign(n, 0.0);
    inverse_mass_.resize(n);
    inverse_inertia_.resize(n);
    mass_.resize(n);
    fixed_.resize(n);
    image_ = s.image;
    last_collision_.assign(n, -std::numeric_limits<double>::infinity());
    block_start_.assign(n, 0.0);
    last_partner_.assign(n, std::numeric_limits<std::uint32_t>::max());
    free_mass_ = 0.0;
    std::vector<Vec<D>> position(n);
    const Cell<D> cell = cell_at(0.0);
    for (std::size_t i = 0; i < n; ++i) {
        Flight<D>& f = flight_[i];
        f.x = s.position[i];
        f.v = s.velocity[i];
        if (scene_.cell.initial_mean_flow && !scene_.boundary_grain(i)) {
            // As BoundaryMotion::start puts it in the state, bit for bit.
            f.v += cell.affine_velocity(f.x);
        }
        if (sheared_) {
            f.v += cell.wrap(f.x, image_[i]); // an image across the gradient axis moves at ±γ̇ L_1
        } else {
            scene_.box.wrap(f.x, image_[i]);
        }
        position[i] = f.x;
        f.t = 0.0;
        f.radius = 0.5 * p.diameter[i];
        const bool fixed = scene_.boundary_grain(i);
        fixed_[i] = fixed ? 1 : 0;
        mass_[i] = p.mass[i];
        inverse_mass_[i] = fixed ? 0.0 : 1.0 / p.mass[i];
        inverse_inertia_[i] = fixed ? 0.0 : 1.0 / p.inertia[i];
        if (!fixed) {
            free_mass_ += p.mass[i];
        }
    }
    // Bodies: their grains take the body's velocity at t = 0 and no spin
    // (BoundaryMotion::start), and the acceleration of its first segment.
    const BoundaryMotion<D> boundary(scene_);
    boundary_acceleration_.assign(n, Vec<D>::Zero());
    body_of_.assign(n, -1);
    arm_.resize(n);
    for (std::size_t i = 0; i < n; ++i) {
        arm_[i] = boundary.arm(i);
    }
    body_.assign(boundary.bodies(), BodyFlight{});
    body_first_.assign(boundary.bodies() + 1, 0);
    body_grains_.clear();
    for (std::size_t b = 0; b < boundary.bodies(); ++b) {
        const Body<D>& body = scene_.bodies[b];
        BodyFlight& f = body_[b];
        f.velocity = body.velocity.at(0.0);
        f.acceleration = body.velocity.acceleration(0.0);
        f.massive = body.any_force_axis(); // massive: the constructor refuses servo axes
        f.isotropic = f.massive;
        for (int a = 0; a < D; ++a) {
            if (body.control[a] == AxisControl::force) {
                f.acceleration[a] = body.force[a] / body.mass;
                f.inverse_mass[a] = 1.0 / body.mass;
            } else {
                f.isotropic = false;
            }
        }
        for (const std::uint32_t i : boundary.grains_of(b)) {
            body_of_[i] = static_cast<std::int32_t>(b);
            flight_[i].v = f.velocity;
            boundary_acceleration_[i] = f.acceleration;
            spin_[i] = zero_spin<D>();
            body_grains_.push_back(i);
        }
        body_first_[b + 1] = static_cast<std::uint32_t>(body_grains_.size());
    }
    wall_.assign(scene_.walls.size(), WallFlight{});
    any_massive_wall_ = false;
    for (std::size_t w = 0; w < scene_.walls.size(); ++w) {
        const Wall<D>& wall = scene_.walls[w];
        WallFlight& f = wall_[w];
        f.tangential_velocity = boundary.imposed_wall_velocity(w);
        if (wall.load_controlled()) {
            f.normal_velocity = wall.velocity.dot(wall.normal);
            f.acceleration = wall.response().external / wall.mass;
            f.inverse_mass = 1.0 / wall.mass;
            any_massive_wall_ = true;
        }
    }
    wall_impulse_.assign(scene_.walls.size(), Vec<D>::Zero());
    body_impulse_.assign(scene_.bodies.size(), Vec<D>::Zero());
    body_angular_impulse_.assign(scene_.bodies.size(), zero_spin<D>());
    now_ = 0.0;
    counts_ = EdCounts{};
    dissipated_ = boundary_work_ = 0.0;

    const double cutoff = model_.lists ? model_.d_max + model_.skin : model_.d_max;
    grid_.set_up(scene_.box, position, cutoff);
    if (sheared_) {
        // A sliding row's stencil is kept for the time the rows take to slide by one cell.
        shear_margin_ = grid_.cell_size(0);
        shear_horizon_ = shear_margin_ / std::abs(shear_speed_);
    }
    for (std::size_t i = 0; i < n; ++i) {
        grid_.insert(static_cast<std::uint32_t>(i), grid_.cell_of_point(position[i]));
    }
    if (model_.lists) {
        centre_ = position;
        build_lists();
    }
    records_.assign(model_.frame_collisions, CollisionRecord<D>{});
    calendar_.reset(n);
    scene_index_.resize(n);
    slot_.resize(n);
    for (std::uint32_t i = 0; i < n; ++i) {
        scene_index_[i] = slot_[i] = i;
    }
    renumberings_ = 0;
    next_renumber_ = model_.renumber_interval;
    if (model_.renumber_interval > 0) {
        renumber();
    }
    if (scene_.cell.initial_mean_flow) {
        State<D> moving = s;
        for (std::uint32_t k = 0; k < n; ++k) {
            moving.position[scene_index_[k]] = flight_[k].x;
            moving.velocity[scene_index_[k]] = flight_[k].v;
        }
        reset_interval(0.0, moving);
    } else {
        reset_interval(0.0, s); // reads the velocities of the responding grains only
    }
    predict_all();
}

template <int D>
void EdEngine<D>::build_lists() {
    const std::size_t n = n_;
    // Within r_i + r_j + skin (0.5 d) of a grain's centre there are at most ~8 disks or ~17
    // spheres even at random close packing: the stride starts above that and grows if a list
    // ever overflows (polydisperse grains).
    lists_.reset(n, D == 2 ? 12 : 32);
    std::array<typename CellGrid<D>::Neighbour, 27> stencil{};
    for (std::uint32_t i = 0; i < n; ++i) {
        const int cells = grid_.stencil(grid_.cell(i), stencil);
        for (int c = 0; c < cells; ++c) {
            for (std::uint32_t j = grid_.first(stencil[c].cell); j != CellGrid<D>::empty;
                 j = grid_.next(j)) {
                if (j <= i || (fixed_[i] && fixed_[j])) {
                    continue;
                }
                const Vec<D> l = centre_[j] + offset_[stencil[c].shift] - centre_[i];
                const double cut = flight_[i].radius + flight_[j].radius + model_.skin;
                if (l.squaredNorm() < cut * cut) {
                    lists_.add(i, j, stencil[c].shift);
                    lists_.add(j, i, shift_codes<D> - 1 - stencil[c].shift);
                }
            }
        }
    }
}

template <int D>
void EdEngine<D>::synchronise(double t, State<D>& out) const {
    const std::size_t n = n_;
    out.resize(n, scene_.wall_count(), scene_.bodies.size());
    const Cell<D> cell = cell_at(t);
    for (std::size_t i = 0; i < n; ++i) {
        const std::uint32_t g = scene_index_[i]; // out is in the scene's order
        const Flight<D>& f = flight_[i];
        const double dt = t - f.t;
        if (fixed_[i]) {
            const Vec<D>& a = boundary_acceleration_[i];
            out.position[g] = f.x + dt * f.v + (0.5 * dt * dt) * a;
            out.velocity[g] = f.v + dt * a;
        } else {
            out.position[g] = f.x + dt * f.v + (0.5 * dt * dt) * gravity_;
            out.velocity[g] = f.v + dt * gravity_;
        }
        out.angular_velocity[g] = spin_[i];
        out.orientation[g] = rotated(orientation_[i], spin_[i], t - orientation_time_[i]);
        out.image[g] = image_[i];
        if (sheared_) {
            out.velocity[g] += cell.wrap(out.position[g], out.image[g]);
        } else {
            scene_.box.wrap(out.position[g], out.image[g]);
        }
    }
    if (sheared_) {
        out.cell.shear_offset = cell.shear_offset;
        out.cell.shear_wraps = cell.shear_wraps;
    }
    for (std::uint32_t w = 0; w < scene_.wall_count(); ++w) {
        out.wall_point[w] = wall_point(w, t);
        out.wall_velocity[w] = wall_velocity(w, t);
    }
    for (std::size_t b = 0; b < scene_.bodies.size(); ++b) {
        const BodyFlight& f = body_[b];
        if (f.massive) {
            const double tau = t - f.t;
            out.body_displacement[b] =
                f.displacement + tau * f.velocity + (0.5 * tau * tau) * f.acceleration;
            out.body_velocity[b] = f.velocity + tau * f.acceleration;
        } else {
            // Imposed on every axis: the program's exact values.
            out.body_displacement[b] = scene_.bodies[b].velocity.displacement(t);
            out.body_velocity[b] = scene_.bodies[b].velocity.at(t);
        }
    }
    out.time = t;
}

template <int D>
void EdEngine<D>::advance_body(std::size_t b) {
    BodyFlight& f = body_[b];
    const double tau = now_ - f.t;
    f.displacement += tau * f.velocity + (0.5 * tau * tau) * f.acceleration;
    f.velocity += tau * f.acceleration;
    f.t = now_;
}

template <int D>
Vec<D> EdEngine<D>::wall_point(std::uint32_t w, double t) const {
    // For a wall of imposed motion s = V = A = 0: p₀ + u t + 0 n, the same bits as
    // Wall::point_at.
    const WallFlight& f = wall_[w];
    const double tau = t - f.t;
    const double s = f.offset + f.normal_velocity * tau + 0.5 * f.acceleration * tau * tau;
    return scene_.walls[w].point + f.tangential_velocity * t + s * scene_.walls[w].normal;
}

template <int D>
Vec<D> EdEngine<D>::wall_velocity(std::uint32_t w, double t) const {
    const WallFlight& f = wall_[w];
    const double v = f.normal_velocity + f.acceleration * (t - f.t);
    return f.tangential_velocity + v * scene_.walls[w].normal;
}

template <int D>
double EdEngine<D>::kinetic_integral(double t) const {
    // Between events K(τ) = K_a + g·P_a τ + M g² τ²/2 (free grains under gravity).
    const double tau = t - kinetic_time_;
    const double gp = gravity_.dot(momentum_);
    const double mg2 = free_mass_ * gravity_.squaredNorm();
    return kinetic_integral_ + kinetic_ * tau + 0.5 * gp * tau * tau + mg2 * tau * tau * tau / 6.0;
}

template <int D>
double EdEngine<D>::peculiar_kinetic_integral(double t) const {
    const double tau = t - shear_time_;
    const double g = shear_rate_;
    return peculiar_integral_ + peculiar_ * tau - 0.5 * g * shear_moment_ * tau * tau +
           g * g * vertical_ * tau * tau * tau / 6.0;
}

template <int D>
double EdEngine<D>::shear_kinetic_integral(double t) const {
    const double tau = t - shear_time_;
    return shear_integral_ + shear_moment_ * tau - 0.5 * shear_rate_ * vertical_ * tau * tau;
}

template <int D>
double EdEngine<D>::shear_offset(double t, std::int64_t& wraps) const {
    // Δ_total = γ̇ L_1 t from Δ = 0 at t = 0 (BoundaryMotion::start), wrapped into
    // [−L_0/2, L_0/2): one product and one rounding, never a sum over events.
    const double total = shear_speed_ * t;
    const double L0 = period_[0];
    double w = std::floor(total / L0 + 0.5);
    double delta = total - w * L0;
    if (delta >= 0.5 * L0) {
        delta -= L0;
        w += 1.0;
    } else if (delta < -0.5 * L0) {
        delta += L0;
        w -= 1.0;
    }
    wraps = static_cast<std::int64_t>(w);
    return delta;
}

template <int D>
Cell<D> EdEngine<D>::cell_at(double t) const {
    Cell<D> c;
    c.lower = scene_.box.lower;
    c.upper = scene_.box.upper;
    c.periodic = scene_.box.periodic;
    if (scene_.cell.defined) {
        c.shear_rate = scene_.cell.shear_rate;
    }
    if (sheared_) {
        c.shear_offset = shear_offset(t, c.shear_wraps);
    }
    return c;
}

template <int D>
void EdEngine<D>::reset_interval(double t, const State<D>& state) {
    // In the scene's order (state's), whatever the engine's numbering: the same sums bit for bit.
    const GrainProperties& grains = scene_.grains;
    double k = 0.0;
    Vec<D> p = Vec<D>::Zero();
    for (std::size_t g = 0; g < n_; ++g) {
        if (!scene_.boundary_grain(g)) {
            k += 0.5 * grains.mass[g] * state.velocity[g].squaredNorm();
            p += grains.mass[g] * state.velocity[g];
        }
    }
    kinetic_ = k;
    momentum_ = p;
    kinetic_time_ = t;
    kinetic_integral_ = 0.0;
    virial_ = 0.0;
    if (cell_sums_) {
        double kp = 0.0, a = 0.0, b = 0.0;
        for (std::size_t g = 0; g < n_; ++g) {
            if (!scene_.boundary_grain(g)) {
                const double m = grains.mass[g];
                Vec<D> dv = state.velocity[g];
                dv[0] -= shear_rate_ * (state.position[g][1] - gradient_centre_);
                kp += 0.5 * m * dv.squaredNorm();
                a += m * dv[0] * dv[1];
                b += m * dv[1] * dv[1];
            }
        }
        peculiar_ = kp;
        shear_moment_ = a;
        vertical_ = b;
        shear_time_ = t;
        peculiar_integral_ = shear_integral_ = shear_virial_ = 0.0;
    }
    std::fill(wall_impulse_.begin(), wall_impulse_.end(), Vec<D>::Zero());
    std::fill(body_impulse_.begin(), body_impulse_.end(), Vec<D>::Zero());
    std::fill(body_angular_impulse_.begin(), body_angular_impulse_.end(), zero_spin<D>());
    record_next_ = 0;
    record_count_ = 0;
    interval_collisions_ = 0;
}

template <int D>
std::string EdEngine<D>::body_name(std::uint32_t body) const {
    return body < n_ ? "grain " + std::to_string(scene_index_[body])
                     : "wall " + std::to_string(body - n_);
}

template <int D>
std::string EdEngine<D>::describe_cluster(std::uint32_t i) const {
    // The grain, then the chain of last partners: the grains that collide among themselves.
    std::vector<std::uint32_t> seen{i};
    std::uint32_t b = i;
    std::string text = body_name(i);
    for (int k = 0; k < 8; ++k) {
        const std::uint32_t next = last_partner_[b];
        if (next == std::numeric_limits<std::uint32_t>::max()) {
            break;
        }
        bool known = false;
        for (std::uint32_t s : seen) {
            known = known || s == next;
        }
        if (known) {
            break;
        }
        seen.push_back(next);
        text += ", " + body_name(next);
        if (next >= n_) {
            break;
        }
        b = next;
    }
    return text;
}

template <int D>
void EdEngine<D>::fail_collapse(std::uint32_t i) const {
    const double span = now_ - block_start_[i];
    const std::string rate = span > 0.0 ? "in " + six_digits(span) + " (rate " +
                                              six_digits(collapse_block / span) + ", above"
                                        : "at one instant (the clock no longer advances; above";
    throw RunFailure("ed: inelastic collapse at t = " + six_digits(now_) + ": " + body_name(i) +
                     " had " + std::to_string(collapse_block) + " collisions " + rate +
                     " the bound " + six_digits(model_.max_collision_rate) +
                     " per grain per unit time, [ed] max_collision_rate); " +
                     "colliding grains (last partners): " + describe_cluster(i) +
                     ". Rigid grains cannot rest in lasting contact; the TC model ([ed] tc > 0) "
                     "makes such collisions elastic");
}

template <int D>
void EdEngine<D>::fail_overlap(std::uint32_t i, std::uint32_t body, double overlap) const {
    throw RunFailure(
        "ed: grain " + std::to_string(i) + " and " +
        (body < n_ ? "grain " + std::to_string(body) : "wall " + std::to_string(body - n_)) +
        " overlap by " + six_digits(overlap) + " at t = " + six_digits(now_) +
        ", more than round-off (" + six_digits(model_.overlap_tolerance) +
        "): a collision was missed");
}

template <int D>
void EdEngine<D>::fail_watchdog(std::uint32_t i, double until) const {
    throw RunFailure("ed: more than " + std::to_string(model_.max_events_per_interval) +
                     " events in the output interval ending at t = " + six_digits(until) +
                     " (stopped at t = " + six_digits(now_) + ", " + describe_cluster(i) +
                     "; [ed] max_events_per_interval)");
}

template <int D>
void EdEngine<D>::fail_impulse(std::uint32_t i, std::uint32_t body) const {
    throw RunFailure("ed: non-finite impulse at t = " + six_digits(now_) + " between " +
                     body_name(i) + " and " + body_name(body));
}

template class EdEngine<2>;
template class EdEngine<3>;

} // namespace grains::ed
