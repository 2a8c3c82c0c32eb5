#pragma once
// Unwrapped position x + n ⊙ L of a grain in a periodic box (n its image count), for tests that
// follow trajectories across periods.
#include "core/scene.hpp"
#include "core/state.hpp"

#include <cstddef>

namespace grains::test {

template <int D>
Vec<D> unwrapped(const Scene<D>& s, const State<D>& st, std::size_t i) {
    Vec<D> x = st.position[i];
    for (int a = 0; a < D; ++a) {
        if (s.box.defined && s.box.periodic[a]) {
            x[a] += st.image[i][a] * (s.box.upper[a] - s.box.lower[a]);
        }
    }
    return x;
}

} // namespace grains::test
