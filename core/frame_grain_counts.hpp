#pragma once
// Per-grain counters a method adds to its frames beyond the state (ed: the collisions of each
// grain since the start), as the HDF5 writer stores them (docs/output.md): one dataset `name` of
// shape (n), uint32, in the frame's group beside position and velocity, in the scene's order of
// the grains. A method without such counters leaves the list empty.
#include <cstdint>
#include <string>
#include <vector>

namespace grains {

struct GrainCounts {
    std::string name;                  // the dataset's name in the frame
    std::vector<std::uint32_t> values; // (n)
};

using FrameGrainCounts = std::vector<GrainCounts>;

} // namespace grains
