#pragma once
// The contact network of one frame (FrameContacts: a method's report, or a frame read back from a
// run file), for the rattler analysis of core/packing_measures.hpp.
//
// A frame lists each contact once, with its raw periodic shift; its key is (min(i, j), max(i, j),
// shift), and the same pair through two images is two contacts. Boundary grains (fixed, or glued
// in a rigid body) are not grains of the packing: like walls they are never removed as rattlers,
// so a contact with one becomes a contact with a wall of the network, numbered after the scene's
// walls (n + walls + rank of the boundary grain); contacts between two boundary grains are left
// out. A contact bears force when |F·n| exceeds `threshold` times the mean |F·n| of the frame,
// F the last step's force when the frame has it (FrameContacts::network_force).
#include "core/contact_network.hpp"
#include "core/frame_contacts.hpp"

#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

namespace grains {

template <int D>
struct FrameNetwork {
    ContactNetwork<D> network;
    std::vector<std::uint8_t> bearing;       // (network contacts) force-bearing
    std::vector<std::uint8_t> frame_bearing; // (frame contacts) force-bearing, in frame order
    // Scratch, kept between calls.
    std::vector<ContactKey> keys;        // (frame contacts kept) their keys
    std::vector<std::uint32_t> frame_of; // (frame contacts kept) their frame index
    std::vector<std::uint32_t> order;
    std::vector<ContactKey> sorted;
    std::vector<std::uint32_t> boundary_rank;
};

// boundary: one flag per grain (empty: none). threshold ≥ 0.
template <int D>
void build_frame_network(const FrameContacts<D>& contacts, std::size_t grains,
                         std::span<const std::uint8_t> boundary, std::size_t walls,
                         double threshold, FrameNetwork<D>& out);

extern template void build_frame_network<2>(const FrameContacts<2>&, std::size_t,
                                            std::span<const std::uint8_t>, std::size_t, double,
                                            FrameNetwork<2>&);
extern template void build_frame_network<3>(const FrameContacts<3>&, std::size_t,
                                            std::span<const std::uint8_t>, std::size_t, double,
                                            FrameNetwork<3>&);

} // namespace grains
