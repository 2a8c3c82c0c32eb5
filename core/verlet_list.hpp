#pragma once
// The candidate contacts of a time-stepping method (md, cd): the pairs of grains, and grains
// and walls, closer than a skin s, kept as the edges of the contact network so that each
// contact's history survives from one list to the next (docs/contact-network.md).
//
// rebuild() wraps the positions into the periodic box, runs the neighbour search with margin s,
// builds the keys (leaving out the pairs a method does not want, e.g. two fixed grains), updates
// the network, and indexes the new list:
//   first[i] … first[i+1]        the contacts whose first body is grain i (key order);
//   j_first[j] … j_first[j+1]    positions in j_contacts of the grain–grain contacts whose second
//                                body is grain j (ascending contact index): the transposed index
//                                a per-grain gather needs;
//   body[c], shift[c]            the second body (grain, or n + w) and the raw periodic shift as a
//                                code Σ (s_a + 1) 3^a; offset[code] and velocity_jump[code] are
//                                the image's displacement and velocity in the state's cell
//                                (core/cell.hpp), refreshed by refresh() when the cell moves.
// Between rebuilds, positions are not wrapped, so the shifts stay valid; a method calls
// rebuild() again when stale(): some grain or wall has moved by more than s/2 since the last
// one, counting half the largest change of an image offset (then no pair can come closer than
// its contact distance unseen), or the Lees–Edwards offset has wrapped (its raw shifts change).
//
// Wrapping in a moving cell changes a grain's velocity (core/cell.hpp, Cell::wrap): rebuild()
// lists the grains it did so for in `velocity_changes`, for the method to apply to its own
// velocity arrays.
#include "core/contact_network.hpp"
#include "core/method_history.hpp"
#include "core/neighbour_search.hpp"
#include "core/scene.hpp"

#include <array>
#include <cstdint>
#include <functional>
#include <vector>

namespace grains {

template <int D>
class VerletList {
  public:
    static constexpr int shift_codes = D == 2 ? 9 : 27;

    VerletList(const Scene<D>& scene, double skin);

    // Rebuilds from `position` (wrapped in place, with the image counters of `state`), the
    // walls at state.wall_point. Pairs of two boundary grains (fixed, or of bodies:
    // Scene::boundary_grain), and boundary grains on walls, are left out: boundary bodies do not
    // interact with each other.
    void rebuild(std::vector<Vec<D>>& position, State<D>& state);

    // A continued run's list (core/method_history.hpp). save() puts in `history` the keys of the
    // list in their order and what stale() compares with: the positions and wall points of the
    // last rebuild, its image offsets and Lees–Edwards wraps, and the rebuild count.
    // restore() takes them back, with the state of the same instant: the indices follow from
    // the keys with the state's image counters (unchanged since the last rebuild: positions are
    // not wrapped between rebuilds) and its cell, as rebuild() made them, so the list holds the
    // same candidates in the same order and every sum over them runs in the same order. The
    // network starts with the keys as new contacts (open, zero force and history): the method
    // sets its state. SceneError if the history does not fit the scene.
    void save(MethodHistory& history) const;
    void restore(const MethodHistory& history, const State<D>& state);

    // True when a grain moved by more than s/2 since the last rebuild (given the largest squared
    // displacement, and counting half the largest change of an image offset), or a wall did,
    // or the Lees–Edwards offset wrapped.
    bool stale(double max_grain_displacement2, const State<D>& state) const;

    // Recomputes offset[] and velocity_jump[] from the state's cell (after the cell moved).
    void refresh(const State<D>& state);

    struct VelocityChange {
        std::uint32_t grain;
        Vec<D> dv;
    };
    std::vector<VelocityChange> velocity_changes; // of the last rebuild's wrapping

    double skin() const { return skin_; }
    std::uint64_t rebuilds() const { return rebuilds_; }
    const std::vector<Vec<D>>& reference() const { return reference_; } // positions at rebuild

    ContactNetwork<D>& network() { return network_; }
    const ContactNetwork<D>& network() const { return network_; }
    std::size_t size() const { return body.size(); }

    std::vector<std::uint32_t> first;      // (n + 1)
    std::vector<std::uint32_t> j_first;    // (n + 1)
    std::vector<std::uint32_t> j_contacts; // (grain–grain contacts)
    std::vector<std::uint32_t> body;       // (m)
    std::vector<std::uint8_t> shift;       // (m)
    std::array<Vec<D>, shift_codes> offset{};
    std::array<Vec<D>, shift_codes> velocity_jump{};
    bool moving_cell = false; // the velocity jumps may be nonzero

  private:
    static ImageCount<D> shift_of_code(int code);
    void index(const State<D>& state);
    bool walls_moved(const State<D>& state, double half_skin2) const;

    const Scene<D>& scene_;
    double skin_;
    NeighbourSearch<D> search_;
    ContactNetwork<D> network_;
    std::vector<ContactKey> keys_;
    std::vector<Vec<D>> reference_;
    std::vector<Vec<D>> wall_reference_;
    std::array<Vec<D>, shift_codes> offset_reference_{}; // offsets at the last rebuild
    std::int64_t wraps_reference_ = 0;
    std::uint64_t rebuilds_ = 0;
};

// Code of a raw periodic shift s ∈ {−1, 0, 1}^D: Σ (s_a + 1) 3^a.
template <int D>
inline std::uint8_t shift_code(const ImageCount<D>& s) {
    int code = 0;
    for (int a = D - 1; a >= 0; --a) {
        code = 3 * code + (s[a] + 1);
    }
    return static_cast<std::uint8_t>(code);
}

extern template class VerletList<2>;
extern template class VerletList<3>;

} // namespace grains
