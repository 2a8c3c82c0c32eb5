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
    std::vector<Vec<D>> wall_point;          // (walls × D) current reference point of walls

    std::size_t size() const { return position.size(); }

    void resize(std::size_t grains, std::size_t walls) {
        position.assign(grains, Vec<D>::Zero());
        velocity.assign(grains, Vec<D>::Zero());
        orientation.assign(grains, identity_orientation<D>());
        angular_velocity.assign(grains, zero_spin<D>());
        image.assign(grains, ImageCount<D>::Zero());
        wall_point.assign(walls, Vec<D>::Zero());
    }
};

} // namespace grains
