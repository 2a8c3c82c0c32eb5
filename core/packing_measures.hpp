#pragma once
// Rattlers and the coordination number of a packing (PHYSICS.md §4).
//
// Rattlers are the grains that carry no force in the contact network. They are found by removing,
// iteratively, the grains with fewer than k force-bearing contacts: a grain's count includes its
// contacts with walls, walls are never removed, and removing a grain lowers the count of its
// grain neighbours, which may then go in turn. The survivors are the largest set S of grains in
// which every grain has at least k force-bearing contacts with grains of S or walls; that set is
// unique (the union of two such sets is one), so the result does not depend on the order of
// removal.
//
// Default k (default_min_contacts):
//   frictionless (μ = 0): k = D + 1. Normal forces push along the contact normals, and a grain
//     is held in every direction only if its normals positively span ℝ^D, which takes at least
//     D + 1 of them (two opposite contacts balance but leave the grain free sideways);
//   frictional (μ > 0):   k = 2. Tangential forces let a grain balance on 2 contacts (equal and
//     opposite forces inside both friction cones), and with k = D + 1 the removal would cascade
//     through a frictional packing: about 13 % of the grains of a μ = 0.3 sphere packing hold
//     exactly 3 contacts.
//
// Coordination. Over the N_nr non-rattlers, with N_gg force-bearing grain–grain contacts between
// two of them and N_gw force-bearing contacts between one of them and a wall:
//   z* = (2 N_gg + N_gw) / N_nr,      the mean number of force-bearing contacts per non-rattler
//                                     (a wall contact counts for its grain only: walls are not
//                                     grains of the average);
//   z*_gg = 2 N_gg / N_nr,            the grain–grain part alone, the usual value for a bulk
//                                     sample whose walls are far or absent.
// Both are 0 when every grain is a rattler (N_nr = 0); non_rattler_count tells that case apart.
//
// Algorithm: one pass over the contacts counts each grain's force-bearing contacts; grains below
// k go into a FIFO queue; popping a grain visits its out- and in-edges in ContactNetwork::graph()
// (the Boost CSR graph, built on demand) and queues each neighbour whose count drops below k.
// Each grain is queued at most once and each contact visited at most twice: O(n + contacts).
#include "core/contact_network.hpp"

#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

namespace grains {

// k = D + 1 without friction, 2 with friction (see above).
constexpr int default_min_contacts(int dimension, double friction) {
    return friction > 0.0 ? 2 : dimension + 1;
}

// mask[c] = 1 if contact c bears force: its normal force magnitude |F_N| = |f·n| exceeds
// `threshold` (force units, ≥ 0), 0 otherwise. Attractive (cohesive) forces bear force too.
// A threshold of a small fraction of the mean |F_N| (1e-6, say) tells numerical noise from load.
// Throws std::invalid_argument for a negative or non-finite threshold.
template <int D>
void force_bearing_mask(const ContactNetwork<D>& network, double threshold,
                        std::vector<std::uint8_t>& mask);

struct RattlerAnalysis {
    int min_contacts = 0;                     // k used
    std::size_t grain_count = 0;              // n
    std::size_t non_rattler_count = 0;        // N_nr
    std::size_t grain_grain_contacts = 0;     // N_gg, force-bearing, between non-rattlers
    std::size_t grain_wall_contacts = 0;      // N_gw, force-bearing, non-rattler to wall
    std::vector<std::uint8_t> non_rattler;    // (grains) 1 for a grain kept, 0 for a rattler
    std::vector<std::uint32_t> contact_count; // (grains) force-bearing contacts of a non-rattler
                                              // with non-rattlers and walls; 0 for a rattler

    std::size_t rattler_count() const { return grain_count - non_rattler_count; }
    double rattler_fraction() const {
        return grain_count == 0
                   ? 0.0
                   : static_cast<double>(rattler_count()) / static_cast<double>(grain_count);
    }
    // z* = (2 N_gg + N_gw) / N_nr
    double coordination() const {
        return non_rattler_count == 0
                   ? 0.0
                   : static_cast<double>(2 * grain_grain_contacts + grain_wall_contacts) /
                         static_cast<double>(non_rattler_count);
    }
    // z*_gg = 2 N_gg / N_nr
    double grain_coordination() const {
        return non_rattler_count == 0 ? 0.0
                                      : static_cast<double>(2 * grain_grain_contacts) /
                                            static_cast<double>(non_rattler_count);
    }

    std::vector<std::uint32_t> scratch_queue; // (grains) removal queue, reused between calls
};

// Removes rattlers: grains with fewer than min_contacts force-bearing contacts, iteratively.
// force_bearing has one entry per contact (force_bearing_mask builds it). Builds the network's
// graph if it is not built. Throws std::invalid_argument if min_contacts < 1 or the mask has the
// wrong length. No allocation once `out`'s buffers have grown (besides the graph's build).
template <int D>
void remove_rattlers(const ContactNetwork<D>& network, std::span<const std::uint8_t> force_bearing,
                     int min_contacts, RattlerAnalysis& out);

extern template void force_bearing_mask<2>(const ContactNetwork<2>&, double,
                                           std::vector<std::uint8_t>&);
extern template void force_bearing_mask<3>(const ContactNetwork<3>&, double,
                                           std::vector<std::uint8_t>&);
extern template void remove_rattlers<2>(const ContactNetwork<2>&, std::span<const std::uint8_t>,
                                        int, RattlerAnalysis&);
extern template void remove_rattlers<3>(const ContactNetwork<3>&, std::span<const std::uint8_t>,
                                        int, RattlerAnalysis&);

} // namespace grains
