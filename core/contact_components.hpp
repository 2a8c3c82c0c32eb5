#pragma once
// Connected components of the grains through their grain–grain contacts: the independent
// sub-problems of a contact-dynamics step, or the clusters of a cohesive medium.
//
// Walls are bodies of infinite mass: an impulse through one grain–wall contact does not move the
// wall, so it does not reach the other grains on that wall. Walls therefore never join
// components; two clusters resting on the same wall are two components, and a grain–wall contact
// belongs to its grain's component. An optional per-contact mask keeps only some contacts (the
// active ones, the cohesive bonds); a contact outside the mask belongs to no component.
//
// The driven boundary (core/boundary.hpp) may couple grains (ComponentCoupling): a rigid body or
// a load-controlled wall that moves under its contacts' load carries an impulse from one of its
// contacts to all the others, so it is a node of the sets, joined by each of its contacts, and
// the grains of such a body are in its component. A body whose motion is wholly imposed is like
// a wall: its contacts join nothing, and belong to the component of their other grain (two
// boundary grains never touch: core/verlet_list.hpp); its grains are components of their own,
// with no contacts.
//
// Algorithm: disjoint sets (boost::disjoint_sets, union by rank and full path compression) over
// the grains, one union per grain–grain contact in the mask, in contact order; O(contacts · α(n))
// and no graph needed, so it runs on the flat key list without building ContactNetwork::graph().
// The partition does not depend on the order of the unions; the labels are then made canonical
// by numbering the components in the order of their smallest grain index (grain 0 is in
// component 0), and each component's contacts and grains are listed in ascending index by a
// counting sort. The output is thus a function of the keys and the mask only.
// docs/contact-network.md compares this with a breadth-first search on the Boost graph and with
// boost::connected_components.
#include "core/contact_key.hpp"
#include "core/contact_network.hpp"

#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

namespace grains {

struct ContactComponents {
    static constexpr std::int32_t outside_mask = -1;

    std::vector<std::uint32_t> grain_component;  // (grains) component of each grain
    std::vector<std::int32_t> contact_component; // (contacts) component, or outside_mask
    std::vector<std::uint32_t> contact_start;    // (components + 1) offsets in contacts
    std::vector<std::uint32_t> contacts;         // component k: [contact_start[k], [k + 1])
    std::vector<std::uint32_t> grain_start;      // (components + 1) offsets in grains
    std::vector<std::uint32_t> grains;           // component k: [grain_start[k], [k + 1])

    // Every grain is in one component; a grain without contacts is a component of its own.
    std::size_t count() const { return grain_start.empty() ? 0 : grain_start.size() - 1; }
    std::span<const std::uint32_t> contacts_of(std::size_t k) const {
        return std::span<const std::uint32_t>(contacts).subspan(
            contact_start[k], contact_start[k + 1] - contact_start[k]);
    }
    std::span<const std::uint32_t> grains_of(std::size_t k) const {
        return std::span<const std::uint32_t>(grains).subspan(grain_start[k],
                                                              grain_start[k + 1] - grain_start[k]);
    }

    // Reused between calls, so that a call allocates nothing once the buffers have grown.
    std::vector<std::uint32_t> scratch_parent; // (grains) disjoint-set parent, then sort cursor
    std::vector<std::uint32_t> scratch_rank;   // (grains) disjoint-set rank, then root label
};

// Which boundary bodies carry impulses between their contacts; empty spans: none (grains couple
// through grain–grain contacts only, walls never).
struct ComponentCoupling {
    std::span<const std::int32_t> grain_body; // (grains) rigid body of each grain, or −1
    std::span<const std::uint8_t> body_moves; // (bodies) 1: moved by its contacts' load
    std::span<const std::uint8_t> wall_moves; // (walls) 1: moved by its contacts' load
};

// Components of grains 0 … grain_count − 1 through the grain–grain contacts among `keys` (key j ≥
// grain_count is a wall) whose mask entry is nonzero, and through the moving boundary bodies of
// `coupling`; an empty mask keeps every contact. Throws std::invalid_argument if the mask is
// neither empty nor one entry per contact, or a coupling span has the wrong size.
void find_components(std::span<const ContactKey> keys, std::size_t grain_count,
                     ContactComponents& out, std::span<const std::uint8_t> mask = {},
                     const ComponentCoupling& coupling = {});

template <int D>
void find_components(const ContactNetwork<D>& network, ContactComponents& out,
                     std::span<const std::uint8_t> mask = {},
                     const ComponentCoupling& coupling = {}) {
    find_components(network.keys(), network.grain_count(), out, mask, coupling);
}

} // namespace grains
