#pragma once
// Coulomb friction as a projection (PHYSICS.md §1): the elastic tangential force F_T is kept
// inside the disk ‖F_T‖ ≤ μ F_N^e, where F_N^e is the elastic part of the normal force only —
// viscous terms take no part in the test (seed §2.1.1). When the trial force lies outside, it is
// scaled back onto the boundary of the cone, keeping its direction: the contact slides.
#include "core/space.hpp"

namespace grains::coulomb {

// Projects `tangential` in place; returns true when the contact slides (the bound was reached).
template <int D>
inline bool project(Vec<D>& tangential, double friction, double elastic_normal) {
    const double bound = friction * (elastic_normal > 0.0 ? elastic_normal : 0.0);
    const double norm2 = tangential.squaredNorm();
    if (norm2 <= bound * bound) {
        return false;
    }
    tangential *= bound / std::sqrt(norm2);
    return true;
}

} // namespace grains::coulomb
