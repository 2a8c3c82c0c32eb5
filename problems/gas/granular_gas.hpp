#pragma once
// A homogeneous granular gas in a fully periodic box, as a scene: the starting point of ed's
// validation (elastic gas, equations of state, homogeneous cooling) and of its benchmark.
//
// n equal grains of diameter d on a simple cubic (3D) or square (2D) lattice of k = ⌈n^{1/D}⌉
// sites a side, the first n sites filled, in a cube of side L with n v_grain = φ L^D; the lattice
// spacing L/k exceeds d up to φ = π/6 (3D) or π/4 (2D). Velocities are Maxwellian, drawn with a
// portable generator (SplitMix64 and Box–Muller: the same numbers on every platform), with the
// total momentum removed and Σ m v² rescaled to exactly D n T (T the granular temperature, in
// energy units). Spins are zero. The crystal melts within a few collisions per grain below
// freezing (φ ≈ 0.49 in 3D, 0.70 in 2D).
#include "core/scene.hpp"

#include <cstdint>

namespace grains {

struct GasSpec {
    std::size_t grains = 1000;
    double solid_fraction = 0.1; // φ
    double diameter = 1.0;
    double density = 1.0;
    double temperature = 1.0; // T: Σ m v² = D n T
    std::uint64_t seed = 1;
};

// The scene: grains, box, seed; duration and output_interval 1, law elastic and smooth
// (e_N = 1, μ = 0). Throws std::invalid_argument when φ does not fit the lattice.
template <int D>
Scene<D> granular_gas(const GasSpec& spec);

extern template Scene<2> granular_gas<2>(const GasSpec&);
extern template Scene<3> granular_gas<3>(const GasSpec&);

} // namespace grains
