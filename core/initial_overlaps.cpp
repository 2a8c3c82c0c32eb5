#include "core/initial_overlaps.hpp"

#include "core/neighbour_search.hpp"

#include <algorithm>
#include <cstdio>

namespace grains {

template <int D>
InitialOverlaps find_initial_overlaps(const Scene<D>& scene, std::size_t report, double tolerance) {
    InitialOverlaps result;
    const State<D>& s = scene.initial;
    const std::vector<double>& d = scene.grains.diameter;
    const std::size_t n = scene.grain_count();
    if (n == 0) {
        return result;
    }
    const Vec<D> L = scene.box.length();
    auto note = [&](std::uint32_t i, std::uint32_t j, double h, double d_small) {
        if (!(h > tolerance * d_small)) {
            return;
        }
        ++result.count;
        if (result.first.size() < report) {
            result.first.push_back({i, j, h});
        }
    };
    // A negative tolerance asks for touching pairs too (gaps below −tolerance d*): the search
    // is widened by that much of the largest diameter, so that no such pair is missed.
    const double margin =
        tolerance < 0.0 ? -tolerance * *std::max_element(d.begin(), d.end()) : 0.0;
    NeighbourSearch<D> search;
    search.rebuild(scene.box, s.position, d, margin);
    search.find_wall_candidates(scene.walls, s.wall_point, s.position, d, margin);
    // Pairs come sorted by i, walls by grain: merging the two lists keeps the report in
    // (i, j) order, walls (bodies n + w) after grains.
    const auto pairs = search.pairs();
    const auto walls = search.wall_candidates();
    std::size_t p = 0, w = 0;
    while (p < pairs.size() || w < walls.size()) {
        const bool take_pair =
            w == walls.size() || (p < pairs.size() && pairs[p].i <= walls[w].grain);
        if (take_pair) {
            const CandidatePair& c = pairs[p++];
            Vec<D> branch = s.position[c.j] - s.position[c.i];
            for (int a = 0; a < D; ++a) {
                branch[a] += c.shift[a] * L[a];
            }
            note(c.i, c.j, 0.5 * (d[c.i] + d[c.j]) - branch.norm(), std::min(d[c.i], d[c.j]));
        } else {
            const WallCandidate& c = walls[w++];
            const Wall<D>& wall = scene.walls[c.wall];
            const double distance = (s.position[c.grain] - s.wall_point[c.wall]).dot(wall.normal);
            note(c.grain, static_cast<std::uint32_t>(n + c.wall), 0.5 * d[c.grain] - distance,
                 d[c.grain]);
        }
    }
    return result;
}

template <int D>
std::string describe_overlaps(const Scene<D>& scene, const InitialOverlaps& overlaps) {
    const std::size_t n = scene.grain_count();
    std::string text = std::to_string(overlaps.count) +
                       (overlaps.count == 1 ? " overlap" : " overlaps") + " at t = 0: ";
    for (std::size_t k = 0; k < overlaps.first.size(); ++k) {
        const InitialOverlap& o = overlaps.first[k];
        char h[32];
        std::snprintf(h, sizeof h, "%.3g", o.overlap);
        text += (k ? ", " : "") + std::string("grain ") + std::to_string(o.i) +
                (o.j < n ? " and grain " + std::to_string(o.j)
                         : " and wall " + std::to_string(o.j - n)) +
                " by " + h;
    }
    if (overlaps.count > overlaps.first.size()) {
        text += ", …";
    }
    return text;
}

template InitialOverlaps find_initial_overlaps<2>(const Scene<2>&, std::size_t, double);
template InitialOverlaps find_initial_overlaps<3>(const Scene<3>&, std::size_t, double);
template std::string describe_overlaps<2>(const Scene<2>&, const InitialOverlaps&);
template std::string describe_overlaps<3>(const Scene<3>&, const InitialOverlaps&);

} // namespace grains
