#include "solvers/free/free_flight.hpp"

namespace grains {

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
        if (scene_.grains.fixed[i]) {
            // Imposed motion: constant velocity and spin, gravity does not act.
            state.position[i] += state.velocity[i] * dt;
            state.orientation[i] = rotated(state.orientation[i], state.angular_velocity[i], dt);
            scene_.box.wrap(state.position[i], state.image[i]);
            continue;
        }
        state.position[i] += state.velocity[i] * dt + 0.5 * g * dt * dt;
        state.velocity[i] += g * dt;
        state.orientation[i] = rotated(state.orientation[i], state.angular_velocity[i], dt);
        scene_.box.wrap(state.position[i], state.image[i]);
    }
    for (std::size_t w = 0; w < scene_.walls.size(); ++w) {
        state.wall_point[w] = scene_.walls[w].point_at(until);
    }
    state.time = until;
    ++steps_;
}

template class FreeFlight<2>;
template class FreeFlight<3>;

} // namespace grains
