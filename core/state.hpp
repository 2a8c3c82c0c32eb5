#pragma once
// State<D>: what evolves during a run (MuJoCo's mjData beside the const mjModel that Scene<D>
// is). Structure of arrays addressed by grain index; every array has one entry per grain.
#include "core/boundary.hpp"
#include "core/space.hpp"

#include <cstddef>
#include <vector>

namespace grains {

template <int D>
struct State {
    double time = 0.0;
    std::vector<Vec<D>> position;            // (n × D) centres, wrapped on periodic axes
    std::vector<Vec<D>> velocity;            // (n × D)
    std::vector<Orientation<D>> orientation; // (n) angle θ in 2D, unit quaternion in 3D
    std::vector<Spin<D>> angular_velocity;   // (n) ω: scalar in 2D, (n × 3) in 3D
    std::vector<ImageCount<D>> image;        // (n × D) periodic wraps of each grain

    // The boundary's own state (core/boundary.hpp). Loads are the force (and torque) the grains
    // exert on a wall or body, at the state's time: md's last force evaluation, cd's
    // percussions over the last output interval and ed's momentum transfers over it, divided by
    // its length (the only meaning a force has for hard grains).
    std::vector<Vec<D>> wall_point;        // (walls × D) current reference point
    std::vector<Vec<D>> wall_velocity;     // (walls × D) its velocity
    std::vector<Vec<D>> wall_force;        // (walls × D) load of the grains on the wall
    std::vector<Vec<D>> body_displacement; // (bodies × D) translation since t = 0
    std::vector<Vec<D>> body_velocity;     // (bodies × D)
    std::vector<Vec<D>> body_force;        // (bodies × D) load of the grains on the body
    std::vector<Spin<D>> body_torque;      // (bodies) their torque about the body's centre
    Cell<D> cell; // the box now: its faces, periodic axes, rates, Lees–Edwards offset

    std::size_t size() const { return position.size(); }

    void resize(std::size_t grains, std::size_t walls, std::size_t bodies = 0) {
        position.assign(grains, Vec<D>::Zero());
        velocity.assign(grains, Vec<D>::Zero());
        orientation.assign(grains, identity_orientation<D>());
        angular_velocity.assign(grains, zero_spin<D>());
        image.assign(grains, ImageCount<D>::Zero());
        wall_point.assign(walls, Vec<D>::Zero());
        wall_velocity.assign(walls, Vec<D>::Zero());
        wall_force.assign(walls, Vec<D>::Zero());
        body_displacement.assign(bodies, Vec<D>::Zero());
        body_velocity.assign(bodies, Vec<D>::Zero());
        body_force.assign(bodies, Vec<D>::Zero());
        body_torque.assign(bodies, zero_spin<D>());
    }
};

} // namespace grains
