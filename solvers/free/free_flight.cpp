#include "solvers/free/free_flight.hpp"

#include "core/errors.hpp"

namespace grains {

template <int D>
FreeFlight<D>::FreeFlight(const Scene<D>& scene) : scene_(scene), boundary_(scene) {
    if (scene.cell.any_stress_axis()) {
        throw SceneError("free: a [cell] stress axis follows the stress of the contacts, and free "
                         "flight has none: use strain_rate axes");
    }
}

template <int D>
void FreeFlight<D>::restore(State<D>& state, const MethodHistory& history) {
    if (!history.empty()) {
        throw SceneError("free: the history handed on is " + history.method +
                         "'s; free flight keeps none");
    }
    boundary_.resume(state);
}

template <int D>
std::vector<std::string> FreeFlight<D>::ignored_inputs() const {
    std::vector<std::string> ignored = {"[law]: free flight has no contacts"};
    if (!scene_.walls.empty()) {
        ignored.push_back("[[wall]]: walls move with their velocity but do not act on grains");
    }
    return ignored;
}

template <int D>
void FreeFlight<D>::advance(State<D>& state, double until) {
    const double dt = until - state.time;
    if (!(dt > 0.0)) {
        return;
    }
    const Vec<D>& g = scene_.gravity;
    for (std::size_t i = 0; i < state.size(); ++i) {
        if (scene_.boundary_grain(i) && !scene_.grains.fixed[i]) {
            continue; // moved with its body below
        }
        if (scene_.grains.fixed[i]) {
            // Imposed motion: constant velocity and spin, gravity does not act.
            state.position[i] += state.velocity[i] * dt;
            state.orientation[i] = rotated(state.orientation[i], state.angular_velocity[i], dt);
            continue;
        }
        state.position[i] += state.velocity[i] * dt + 0.5 * g * dt * dt;
        state.velocity[i] += g * dt;
        state.orientation[i] = rotated(state.orientation[i], state.angular_velocity[i], dt);
    }
    move_boundary(state, until);
    // The cell at `until` (its rates are imposed: free flight refuses stress axes), then every
    // grain into it; a free grain that crosses a face of a moving cell takes its image's velocity.
    boundary_.advance_cell(state.cell, dt);
    for (std::size_t i = 0; i < state.size(); ++i) {
        const Vec<D> dv = state.cell.wrap(state.position[i], state.image[i]);
        if (!scene_.boundary_grain(i)) {
            state.velocity[i] += dv;
        }
    }
    state.time = until;
    ++steps_;
}

template <int D>
void FreeFlight<D>::move_boundary(State<D>& state, double until) const {
    const double dt = until - state.time;
    // A force axis under no load: a servo's velocity F_ext/g_p, a mass's parabola.
    const auto unloaded = [dt](const LoadResponse& r, double& x, double& v) {
        if (r.servo()) {
            v = r.external / r.servo_gain;
            x += v * dt;
        } else {
            x += v * dt + 0.5 * (r.external / r.mass) * dt * dt;
            v += (r.external / r.mass) * dt;
        }
    };
    for (std::size_t w = 0; w < scene_.walls.size(); ++w) {
        const Wall<D>& wall = scene_.walls[w];
        if (!wall.load_controlled()) {
            state.wall_point[w] = boundary_.imposed_wall_point(w, until);
            continue;
        }
        const Vec<D>& n = wall.normal;
        double x = (state.wall_point[w] - wall.point).dot(n);
        double v = state.wall_velocity[w].dot(n);
        unloaded(wall.response(), x, v);
        state.wall_point[w] = boundary_.imposed_wall_point(w, until) + x * n;
        state.wall_velocity[w] = boundary_.imposed_wall_velocity(w) + v * n;
    }
    for (std::size_t b = 0; b < scene_.bodies.size(); ++b) {
        const Body<D>& body = scene_.bodies[b];
        Vec<D>& x = state.body_displacement[b];
        Vec<D>& v = state.body_velocity[b];
        const Vec<D> before = x;
        const Vec<D> imposed_x = boundary_.imposed_body_displacement(b, until);
        const Vec<D> imposed_v = boundary_.imposed_body_velocity(b, until);
        for (int a = 0; a < D; ++a) {
            if (body.control[a] == AxisControl::velocity) {
                x[a] = imposed_x[a];
                v[a] = imposed_v[a];
            } else {
                unloaded(body.response(a), x[a], v[a]);
            }
        }
        for (const std::uint32_t i : boundary_.grains_of(b)) {
            state.position[i] += x - before;
            state.velocity[i] = v;
        }
    }
}

template class FreeFlight<2>;
template class FreeFlight<3>;

} // namespace grains
