#pragma once
// Bitwise comparison of arrays and states, for the tests that a run is the same bit for bit
// (threads, continuation).
#include "core/state.hpp"

#include <cstring>
#include <vector>

namespace grains::test {

template <class T>
bool same_bits(const std::vector<T>& a, const std::vector<T>& b) {
    return a.size() == b.size() &&
           (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(T)) == 0);
}

// Time, grains, walls and the Lees–Edwards offset of two states.
template <int D>
bool same_state(const State<D>& a, const State<D>& b) {
    return a.time == b.time && same_bits(a.position, b.position) &&
           same_bits(a.velocity, b.velocity) && same_bits(a.angular_velocity, b.angular_velocity) &&
           same_bits(a.orientation, b.orientation) && same_bits(a.image, b.image) &&
           same_bits(a.wall_point, b.wall_point) && same_bits(a.wall_velocity, b.wall_velocity) &&
           a.cell.shear_offset == b.cell.shear_offset;
}

} // namespace grains::test
