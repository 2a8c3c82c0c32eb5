#include "core/contact_components.hpp"

#include <boost/pending/disjoint_sets.hpp>
#include <boost/property_map/property_map.hpp>

#include <limits>
#include <stdexcept>
#include <string>

namespace grains {

namespace {

constexpr std::uint32_t unlabelled = std::numeric_limits<std::uint32_t>::max();

// Counting sort of items by label into CSR form: start[k] … start[k + 1] − 1 lists, in ascending
// item order, the items of label k. `cursor` is scratch of at least `labels` entries.
template <class LabelOf>
void bucket_by_label(std::size_t items, std::size_t labels, LabelOf label_of,
                     std::vector<std::uint32_t>& start, std::vector<std::uint32_t>& listing,
                     std::vector<std::uint32_t>& cursor) {
    start.assign(labels + 1, 0);
    for (std::size_t x = 0; x < items; ++x) {
        const std::int64_t k = label_of(x);
        if (k >= 0) {
            ++start[static_cast<std::size_t>(k) + 1];
        }
    }
    for (std::size_t k = 0; k < labels; ++k) {
        start[k + 1] += start[k];
    }
    listing.resize(start[labels]);
    cursor.assign(start.begin(), start.end() - 1);
    for (std::size_t x = 0; x < items; ++x) {
        const std::int64_t k = label_of(x);
        if (k >= 0) {
            listing[cursor[static_cast<std::size_t>(k)]++] = static_cast<std::uint32_t>(x);
        }
    }
}

} // namespace

void find_components(std::span<const ContactKey> keys, std::size_t grain_count,
                     ContactComponents& out, std::span<const std::uint8_t> mask,
                     const ComponentCoupling& coupling) {
    const std::size_t n = grain_count;
    const std::size_t m = keys.size();
    if (!mask.empty() && mask.size() != m) {
        throw std::invalid_argument("find_components: the mask has " + std::to_string(mask.size()) +
                                    " entries for " + std::to_string(m) + " contacts");
    }
    if (!coupling.grain_body.empty() && coupling.grain_body.size() != n) {
        throw std::invalid_argument("find_components: the coupling has " +
                                    std::to_string(coupling.grain_body.size()) + " grains for " +
                                    std::to_string(n));
    }
    auto in_mask = [&](std::size_t c) { return mask.empty() || mask[c] != 0; };

    // Nodes: the grains, then the bodies, then the walls. A grain of a moving body is its
    // body's node; a grain of a body of imposed motion, and a wall that does not move, are no
    // node (`none`): they join nothing.
    const std::size_t bodies = coupling.body_moves.size();
    const std::size_t nodes = n + bodies + coupling.wall_moves.size();
    const std::uint32_t none = unlabelled;
    auto grain_node = [&](std::uint32_t g) -> std::uint32_t {
        const std::int32_t b = coupling.grain_body.empty() ? -1 : coupling.grain_body[g];
        if (b < 0) {
            return g;
        }
        const std::size_t body = static_cast<std::size_t>(b);
        if (body >= bodies) {
            throw std::invalid_argument("find_components: grain " + std::to_string(g) +
                                        " is in body " + std::to_string(b) + " of " +
                                        std::to_string(bodies));
        }
        return coupling.body_moves[body] != 0 ? static_cast<std::uint32_t>(n + body) : none;
    };
    auto second_node = [&](std::uint32_t j) -> std::uint32_t {
        if (j < n) {
            return grain_node(j);
        }
        const std::size_t w = j - n;
        return w < coupling.wall_moves.size() && coupling.wall_moves[w] != 0
                   ? static_cast<std::uint32_t>(n + bodies + w)
                   : none;
    };

    std::vector<std::uint32_t>& parent = out.scratch_parent;
    std::vector<std::uint32_t>& rank = out.scratch_rank;
    parent.resize(nodes);
    rank.resize(nodes);
    const boost::typed_identity_property_map<std::uint32_t> identity;
    auto rank_map = boost::make_iterator_property_map(rank.data(), identity);
    auto parent_map = boost::make_iterator_property_map(parent.data(), identity);
    boost::disjoint_sets<decltype(rank_map), decltype(parent_map)> sets(rank_map, parent_map);
    for (std::size_t g = 0; g < nodes; ++g) {
        sets.make_set(static_cast<std::uint32_t>(g));
    }
    for (std::size_t c = 0; c < m; ++c) {
        const ContactKey& k = keys[c];
        if (k.i >= n) {
            throw std::invalid_argument("find_components: contact " + std::to_string(c) +
                                        " has grain " + std::to_string(k.i) + " of " +
                                        std::to_string(n));
        }
        // Walls (j ≥ n) carry no impulse from one grain to another unless they move: without a
        // coupling they join nothing.
        if (!in_mask(c)) {
            continue;
        }
        const std::uint32_t a = grain_node(k.i), b = second_node(k.j);
        if (a != none && b != none) {
            sets.union_set(a, b);
        }
    }

    // Canonical labels: components numbered in the order of their smallest grain. The rank array
    // has served its purpose and holds the label of each root.
    std::vector<std::uint32_t>& root_label = rank;
    std::fill(root_label.begin(), root_label.end(), unlabelled);
    out.grain_component.resize(n);
    std::uint32_t count = 0;
    for (std::size_t g = 0; g < n; ++g) {
        const std::uint32_t node = grain_node(static_cast<std::uint32_t>(g));
        const std::uint32_t r = sets.find_set(node == none ? static_cast<std::uint32_t>(g) : node);
        if (root_label[r] == unlabelled) {
            root_label[r] = count++;
        }
        out.grain_component[g] = root_label[r];
    }

    // A contact belongs to the component of its first grain, or of its second when the first is
    // no node (a grain of a body of imposed motion).
    out.contact_component.resize(m);
    for (std::size_t c = 0; c < m; ++c) {
        if (!in_mask(c)) {
            out.contact_component[c] = ContactComponents::outside_mask;
            continue;
        }
        const ContactKey& k = keys[c];
        const bool first_joins = grain_node(k.i) != none || k.j >= n;
        out.contact_component[c] =
            static_cast<std::int32_t>(out.grain_component[first_joins ? k.i : k.j]);
    }

    // The parent array is free now: it serves as the cursor of the counting sorts.
    bucket_by_label(
        m, count, [&](std::size_t c) { return std::int64_t{out.contact_component[c]}; },
        out.contact_start, out.contacts, parent);
    bucket_by_label(
        n, count, [&](std::size_t g) { return std::int64_t{out.grain_component[g]}; },
        out.grain_start, out.grains, parent);
}

} // namespace grains
