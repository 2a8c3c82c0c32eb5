#pragma once
// The scene header of a pack under gravity between a floor and a servo-controlled lid, periodic
// along x, with md's and cd's settings for grains pressed or falling into lasting contacts: the
// continuation and stage tests (tests/solvers/restart_test.cpp, stages_test.cpp) add the grains.
#include <sstream>
#include <string>

namespace grains::test {

// A box [0, width] × [−1, top], the lid at height `lid`.
inline std::string walled_pack(double width, double top, double lid) {
    std::ostringstream s;
    s << R"(dimension = 2
duration = 0.2
output_interval = 0.02
gravity = [0, -9.81]
[law]
kn = 1e4
friction = 0.4
restitution = 0.3
[md]
allow_initial_overlap = true
[cd]
timestep = 4e-3
tolerance = 1e-8
initial_overlap = 0.1
[box]
lower = [0, -1]
upper = [)"
      << width << ", " << top << R"(]
periodic = [true, false]
[[wall]]
point = [0, 0]
normal = [0, 1]
[[wall]]
point = [0, )"
      << lid << R"(]
normal = [0, -1]
pressure = 2
servo_gain = 50
)";
    return s.str();
}

} // namespace grains::test
