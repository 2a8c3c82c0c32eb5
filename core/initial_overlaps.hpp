#pragma once
// Grains that overlap each other or a wall in a scene's initial state. Rigid-grain methods (cd,
// ed) refuse such scenes; md accepts them only with `[md] allow_initial_overlap = true`.
//
// An overlap is counted when the surfaces interpenetrate by more than a round-off tolerance:
// h > 1e-9 d* for a pair (d* the smaller diameter), so that grains placed exactly in contact on
// a lattice, whose distance may come out a few ulps short of (d_i + d_j)/2, are not reported.
#include "core/scene.hpp"

#include <cstdint>
#include <string>
#include <vector>

namespace grains {

struct InitialOverlap {
    std::uint32_t i = 0;  // grain
    std::uint32_t j = 0;  // body: grain, or n + w for wall w
    double overlap = 0.0; // h > 0
};

struct InitialOverlaps {
    std::size_t count = 0;             // all overlapping pairs
    std::vector<InitialOverlap> first; // the first few, in (i, j) order
};

// Relative tolerance on h / d* below which touching grains are not overlapping.
inline constexpr double overlap_tolerance = 1e-9;

// Overlaps larger than `tolerance` × the smaller diameter of the pair. A negative tolerance
// counts touching pairs as well: every pair whose gap is below −tolerance × d*.
template <int D>
InitialOverlaps find_initial_overlaps(const Scene<D>& scene, std::size_t report = 5,
                                      double tolerance = overlap_tolerance);

// "grains 3 and 4 overlap by 0.01 (3 pairs in all; first: …)", for error messages.
template <int D>
std::string describe_overlaps(const Scene<D>& scene, const InitialOverlaps& overlaps);

extern template InitialOverlaps find_initial_overlaps<2>(const Scene<2>&, std::size_t, double);
extern template InitialOverlaps find_initial_overlaps<3>(const Scene<3>&, std::size_t, double);
extern template std::string describe_overlaps<2>(const Scene<2>&, const InitialOverlaps&);
extern template std::string describe_overlaps<3>(const Scene<3>&, const InitialOverlaps&);

} // namespace grains
