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
                     ContactComponents& out, std::span<const std::uint8_t> mask) {
    const std::size_t n = grain_count;
    const std::size_t m = keys.size();
    if (!mask.empty() && mask.size() != m) {
        throw std::invalid_argument("find_components: the mask has " + std::to_string(mask.size()) +
                                    " entries for " + std::to_string(m) + " contacts");
    }
    auto in_mask = [&](std::size_t c) { return mask.empty() || mask[c] != 0; };

    std::vector<std::uint32_t>& parent = out.scratch_parent;
    std::vector<std::uint32_t>& rank = out.scratch_rank;
    parent.resize(n);
    rank.resize(n);
    const boost::typed_identity_property_map<std::uint32_t> identity;
    auto rank_map = boost::make_iterator_property_map(rank.data(), identity);
    auto parent_map = boost::make_iterator_property_map(parent.data(), identity);
    boost::disjoint_sets<decltype(rank_map), decltype(parent_map)> sets(rank_map, parent_map);
    for (std::size_t g = 0; g < n; ++g) {
        sets.make_set(static_cast<std::uint32_t>(g));
    }
    for (std::size_t c = 0; c < m; ++c) {
        const ContactKey& k = keys[c];
        if (k.i >= n) {
            throw std::invalid_argument("find_components: contact " + std::to_string(c) +
                                        " has grain " + std::to_string(k.i) + " of " +
                                        std::to_string(n));
        }
        // Walls (j ≥ n) carry no impulse from one grain to another: they join nothing.
        if (k.j < n && in_mask(c)) {
            sets.union_set(k.i, k.j);
        }
    }

    // Canonical labels: components numbered in the order of their smallest grain. The rank array
    // has served its purpose and holds the label of each root.
    std::vector<std::uint32_t>& root_label = rank;
    std::fill(root_label.begin(), root_label.end(), unlabelled);
    out.grain_component.resize(n);
    std::uint32_t count = 0;
    for (std::size_t g = 0; g < n; ++g) {
        const std::uint32_t r = sets.find_set(static_cast<std::uint32_t>(g));
        if (root_label[r] == unlabelled) {
            root_label[r] = count++;
        }
        out.grain_component[g] = root_label[r];
    }

    out.contact_component.resize(m);
    for (std::size_t c = 0; c < m; ++c) {
        out.contact_component[c] = in_mask(c)
                                       ? static_cast<std::int32_t>(out.grain_component[keys[c].i])
                                       : ContactComponents::outside_mask;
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
