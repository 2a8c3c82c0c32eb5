#pragma once
// Observables computed the same way for every method, so that runs compare column by column:
// the series every run writes before the method's own.
//
//   translational_energy  Σ m v²/2
//   rotational_energy     Σ I ω²/2
//   kinetic_energy        their sum
//   gravitational_energy  −Σ m g · x̃, with x̃ the unwrapped position x + n ⊙ L (a grain that
//                         crosses a periodic boundary along gravity keeps losing height)
//   momentum_x, _y, _z    Σ m v
//
// Sums run over the free grains: fixed grains and the grains of rigid bodies are boundary
// bodies like walls, and the boundary's motion is no part of the system's energy (its work on
// the grains is: md's boundary_work).
#include "core/scene.hpp"
#include "core/state.hpp"

#include <span>
#include <string>
#include <vector>

namespace grains {

template <int D>
std::vector<std::string> common_series_names();

// Fills `out` (size common_series_names<D>().size()) in that order. Summation runs in grain
// order, serially: the same state gives the same bits.
template <int D>
void common_series_values(const Scene<D>& scene, const State<D>& state, std::span<double> out);

template <int D>
double kinetic_energy(const Scene<D>& scene, const State<D>& state);

extern template std::vector<std::string> common_series_names<2>();
extern template std::vector<std::string> common_series_names<3>();
extern template void common_series_values<2>(const Scene<2>&, const State<2>&, std::span<double>);
extern template void common_series_values<3>(const Scene<3>&, const State<3>&, std::span<double>);
extern template double kinetic_energy<2>(const Scene<2>&, const State<2>&);
extern template double kinetic_energy<3>(const Scene<3>&, const State<3>&);

} // namespace grains
