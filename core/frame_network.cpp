#include "core/frame_network.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>

namespace grains {

template <int D>
void build_frame_network(const FrameContacts<D>& c, std::size_t grains,
                         std::span<const std::uint8_t> boundary, std::size_t walls,
                         double threshold, FrameNetwork<D>& out) {
    const std::size_t m = c.size();
    const std::vector<Vec<D>>& force = c.network_force();
    out.boundary_rank.assign(grains, 0);
    std::uint32_t boundary_count = 0;
    for (std::size_t g = 0; g < boundary.size() && g < grains; ++g) {
        if (boundary[g] != 0) {
            out.boundary_rank[g] = boundary_count++;
        }
    }
    const auto n = static_cast<std::uint32_t>(grains);
    const auto first_pseudo_wall = static_cast<std::uint32_t>(grains + walls);
    auto is_boundary = [&](std::uint32_t g) {
        return g < n && g < boundary.size() && boundary[g] != 0;
    };

    double mean = 0.0;
    for (std::size_t k = 0; k < m; ++k) {
        mean += std::abs(force[k].dot(c.normal[k]));
    }
    mean = m > 0 ? mean / static_cast<double>(m) : 0.0;
    out.frame_bearing.resize(m);
    out.keys.clear();
    out.frame_of.clear();
    for (std::size_t k = 0; k < m; ++k) {
        out.frame_bearing[k] = std::abs(force[k].dot(c.normal[k])) > threshold * mean ? 1 : 0;
        const std::uint32_t i = c.i[k], j = c.j[k];
        if (is_boundary(i) && is_boundary(j)) {
            continue;
        }
        ContactKey key;
        if (is_boundary(i) || is_boundary(j)) {
            key.i = is_boundary(i) ? j : i;
            key.j = first_pseudo_wall + out.boundary_rank[is_boundary(i) ? i : j];
        } else if (j >= n) {
            key.i = i;
            key.j = j;
        } else {
            key.i = std::min(i, j);
            key.j = std::max(i, j);
            for (int a = 0; a < D; ++a) {
                key.image[a] = i < j ? c.shift[k][a] : -c.shift[k][a];
            }
        }
        out.keys.push_back(key);
        out.frame_of.push_back(static_cast<std::uint32_t>(k));
    }
    out.order.resize(out.keys.size());
    std::iota(out.order.begin(), out.order.end(), std::uint32_t{0});
    std::sort(out.order.begin(), out.order.end(), [&](std::uint32_t a, std::uint32_t b) {
        return out.keys[a] < out.keys[b] || (out.keys[a] == out.keys[b] && a < b);
    });
    // A frame may list a pair twice (ed: one record per collision): one contact of the network,
    // force-bearing if any of its records is.
    out.sorted.clear();
    out.bearing.clear();
    for (std::uint32_t q : out.order) {
        const std::uint8_t bears = out.frame_bearing[out.frame_of[q]];
        if (!out.sorted.empty() && out.sorted.back() == out.keys[q]) {
            out.bearing.back() = std::max(out.bearing.back(), bears);
            continue;
        }
        out.sorted.push_back(out.keys[q]);
        out.bearing.push_back(bears);
    }
    out.network = ContactNetwork<D>(grains, walls + boundary_count);
    out.network.update(out.sorted);
}

template void build_frame_network<2>(const FrameContacts<2>&, std::size_t,
                                     std::span<const std::uint8_t>, std::size_t, double,
                                     FrameNetwork<2>&);
template void build_frame_network<3>(const FrameContacts<3>&, std::size_t,
                                     std::span<const std::uint8_t>, std::size_t, double,
                                     FrameNetwork<3>&);

} // namespace grains
