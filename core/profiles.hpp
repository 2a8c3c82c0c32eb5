#pragma once
// The profiles across the gradient axis of one output instant (core/measurements.hpp), as the run
// writer stores them (docs/output.md, /profiles).
#include "core/space.hpp"

#include <cstddef>
#include <vector>

namespace grains {

template <int D>
using Tensor = Eigen::Matrix<double, D, D>;

// The profiles of one instant: N layers, layer k spans [lower + k h, lower + (k + 1) h) along
// the gradient axis, h = (upper − lower)/N.
template <int D>
struct Profiles {
    double lower = 0.0;
    double upper = 0.0;
    std::vector<double> solid_fraction;       // (N)
    std::vector<Vec<D>> velocity;             // (N) mass-weighted mean velocity of the layer
    std::vector<double> velocity_fluctuation; // (N) √⟨|v − ū|²⟩, mass-weighted
    std::vector<Tensor<D>> stress;            // (N) contact + kinetic
    std::vector<double> inertial_number;      // (N)
    std::size_t size() const { return solid_fraction.size(); }
};

} // namespace grains
