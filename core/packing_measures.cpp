#include "core/packing_measures.hpp"

#include <boost/range/iterator_range.hpp>

#include <cmath>
#include <stdexcept>
#include <string>

namespace grains {

template <int D>
void force_bearing_mask(const ContactNetwork<D>& network, double threshold,
                        std::vector<std::uint8_t>& mask) {
    if (!(threshold >= 0.0) || !std::isfinite(threshold)) {
        throw std::invalid_argument("force_bearing_mask: the threshold must be finite and >= 0, "
                                    "got " +
                                    std::to_string(threshold));
    }
    const std::span<const Vec<D>> f = network.force();
    const std::span<const Vec<D>> n = network.normal();
    mask.resize(network.size());
    for (std::size_t c = 0; c < mask.size(); ++c) {
        mask[c] = std::abs(f[c].dot(n[c])) > threshold ? 1 : 0;
    }
}

template <int D>
void remove_rattlers(const ContactNetwork<D>& network, std::span<const std::uint8_t> force_bearing,
                     int min_contacts, RattlerAnalysis& out) {
    const std::size_t n = network.grain_count();
    const std::size_t m = network.size();
    if (min_contacts < 1) {
        throw std::invalid_argument("remove_rattlers: min_contacts must be >= 1, got " +
                                    std::to_string(min_contacts));
    }
    if (force_bearing.size() != m) {
        throw std::invalid_argument("remove_rattlers: the force-bearing mask has " +
                                    std::to_string(force_bearing.size()) + " entries for " +
                                    std::to_string(m) + " contacts");
    }
    const std::span<const ContactKey> keys = network.keys();
    const auto k = static_cast<std::uint32_t>(min_contacts);

    // Force-bearing contacts of each grain, walls included.
    std::vector<std::uint32_t>& count = out.contact_count;
    count.assign(n, 0);
    for (std::size_t c = 0; c < m; ++c) {
        if (force_bearing[c] != 0) {
            ++count[keys[c].i];
            if (keys[c].j < n) {
                ++count[keys[c].j];
            }
        }
    }

    // A grain leaves `kept` when it is queued; its neighbours' counts drop when it is popped.
    std::vector<std::uint8_t>& kept = out.non_rattler;
    kept.assign(n, 1);
    std::vector<std::uint32_t>& queue = out.scratch_queue;
    queue.clear();
    queue.reserve(n);
    for (std::size_t g = 0; g < n; ++g) {
        if (count[g] < k) {
            kept[g] = 0;
            queue.push_back(static_cast<std::uint32_t>(g));
        }
    }
    auto lose_contact = [&](std::uint32_t h) {
        if (h < n && kept[h] != 0 && --count[h] < k) {
            kept[h] = 0;
            queue.push_back(h);
        }
    };
    if (!queue.empty()) {
        const ContactGraph& graph = network.graph();
        const auto edge_index = get(boost::edge_index, graph);
        for (std::size_t head = 0; head < queue.size(); ++head) {
            const std::uint32_t g = queue[head];
            for (const auto e : boost::make_iterator_range(out_edges(g, graph))) {
                if (force_bearing[get(edge_index, e)] != 0) {
                    lose_contact(target(e, graph)); // a grain j > g or a wall
                }
            }
            for (const auto e : boost::make_iterator_range(in_edges(g, graph))) {
                if (force_bearing[get(edge_index, e)] != 0) {
                    lose_contact(source(e, graph)); // a grain i < g
                }
            }
        }
    }

    out.min_contacts = min_contacts;
    out.grain_count = n;
    out.non_rattler_count = n - queue.size();
    out.grain_grain_contacts = 0;
    out.grain_wall_contacts = 0;
    for (std::size_t c = 0; c < m; ++c) {
        if (force_bearing[c] == 0 || kept[keys[c].i] == 0) {
            continue;
        }
        if (keys[c].j >= n) {
            ++out.grain_wall_contacts;
        } else if (kept[keys[c].j] != 0) {
            ++out.grain_grain_contacts;
        }
    }
    for (std::size_t g = 0; g < n; ++g) {
        if (kept[g] == 0) {
            count[g] = 0;
        }
    }
}

template void force_bearing_mask<2>(const ContactNetwork<2>&, double, std::vector<std::uint8_t>&);
template void force_bearing_mask<3>(const ContactNetwork<3>&, double, std::vector<std::uint8_t>&);
template void remove_rattlers<2>(const ContactNetwork<2>&, std::span<const std::uint8_t>, int,
                                 RattlerAnalysis&);
template void remove_rattlers<3>(const ContactNetwork<3>&, std::span<const std::uint8_t>, int,
                                 RattlerAnalysis&);

} // namespace grains
