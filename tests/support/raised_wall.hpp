#pragma once
// A floor raised at 0.5 under one grain, with md's and cd's steps: the scene the continuation
// and stage tests (tests/solvers/restart_test.cpp, stages_test.cpp) change the wall's velocity
// in, by `from` or by a stage.
#include <string>

namespace grains::test {

inline std::string raised_wall_scene() {
    return R"(dimension = 2
duration = 1
output_interval = 0.1
[law]
kn = 1e4
[cd]
timestep = 0.01
[[wall]]
point = [0, 0]
normal = [0, 1]
velocity = [0, 0.5]
[[grain]]
position = [0, 5]
diameter = 1
density = 1
)";
}

} // namespace grains::test
