#pragma once
// ContactNetwork<D>: the contacts between bodies, their identity from one detection to the next,
// and the per-contact data every method reads and writes.
//
// Layout. Contact c (0 … size()−1) is the edge of the contact graph between body keys()[c].i
// (a grain) and body keys()[c].j (a grain j > i, or wall w numbered n + w, core/index.hpp).
// Its data lives in flat arrays addressed by c (structure of arrays), in two groups:
//
//   geometry, measured by the contact-geometry stage (core/contact_geometry.hpp):
//   normal(c)              unit normal n, from body i towards body j        (contacts × D)
//   gap(c)                 signed gap g: < 0 is an overlap                    (contacts)
//   state, carried from one update to the next:
//   force(c)               force f exerted by body i on body j; its normal
//                          part F_N = f·n is > 0 for a repulsive contact     (contacts × D)
//   tangential_history(c)  tangential spring or displacement ξ               (contacts × D)
//   status(c)              open, sticking or sliding                          (contacts)
//
// The normal is carried too, with NaN for a new contact: the tangential spring is transported
// from the plane of the previous evaluation's normal to the new one (laws/tangential_history.hpp),
// so a method reads the old normal before the stage overwrites it. The gap is not carried (NaN
// after an update until measured): nothing needs the old one, and moving it would add to the
// memory traffic of an update (docs/performance.md).
// The keys are kept sorted by (i, j, image) (core/contact_key.hpp), so the graph is an index
// over these arrays, not a heap of small objects.
//
// Identity. update(keys) replaces the contact list by a new sorted one and matches the two lists
// by a linear merge, O(old + new) with no hashing: a contact whose key (pair and wrap-invariant
// periodic image) is in both lists survives and keeps its state; a new key starts open with zero
// force and history. previous_index(c) records where contact c was in the previous list (or
// no_previous), so a method carries its own per-contact arrays (warm-start percussions, springs)
// with carry(). The same pair seen through two periodic images is two contacts.
//
// Because both lists are sorted, the surviving contacts keep their relative order: the map
// c ↦ previous_index(c) is increasing on survivors. Carrying is then done in place, without a
// scratch buffer: an ascending pass moves the entries that move towards the front
// (previous_index(c) > c), a descending pass moves those that move towards the back and fills the
// new ones (no source is overwritten before it is read; docs/contact-network.md gives the proof).
//
// The Boost.Graph view, graph(), is a bidirectional compressed_sparse_row_graph over the bodies
// with edge c = contact c. It is built on demand (lazily) after an update, so that update() costs
// only the merge; solvers' inner loops run over the flat arrays, not through graph iterators.
//
// Keys from candidates. contact_keys_from_candidates() turns the neighbour search's candidate
// pairs (i, j, raw shift s) and grain–wall candidates into sorted keys, with the wrap-invariant
// image s' = s + n_i − n_j from the image counters (core/boundary.hpp); contact_shift() is the
// inverse, giving the raw shift of a contact from its key and the current image counters.
#include "core/boundary.hpp"
#include "core/contact_key.hpp"
#include "core/space.hpp"

#include <boost/graph/compressed_sparse_row_graph.hpp>

#include <array>
#include <concepts>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <ranges>
#include <span>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <vector>

namespace grains {

enum class ContactStatus : std::uint8_t { open, sticking, sliding };

// Vertices are bodies (grains 0 … n−1, walls n … n + n_walls − 1); edge c, with
// get(boost::edge_index, graph, e) == c, is contact c, from body i to body j. in_edges(v) lists
// the contacts whose second body is v, so a vertex's contacts are its out- and in-edges.
using ContactGraph = boost::compressed_sparse_row_graph<boost::bidirectionalS, boost::no_property,
                                                        boost::no_property, boost::no_property,
                                                        std::uint32_t, std::uint32_t>;

// What an update changed: contacts kept from the previous list, new ones, and the ones that left.
struct ContactTurnover {
    std::size_t kept = 0;
    std::size_t created = 0;
    std::size_t removed = 0;
};

template <int D>
class ContactNetwork {
  public:
    static constexpr std::int32_t no_previous = -1;
    // Contact indices are stored as std::int32_t in previous_index().
    static constexpr std::size_t max_contacts = std::numeric_limits<std::int32_t>::max();

    ContactNetwork() = default;
    // Throws std::invalid_argument if grains + walls does not fit a 32-bit body index.
    ContactNetwork(std::size_t grains, std::size_t walls);

    std::size_t grain_count() const { return grains_; }
    std::size_t wall_count() const { return walls_; }
    std::size_t body_count() const { return grains_ + walls_; }
    std::size_t size() const { return keys_.size(); }
    // Number of contacts before the last update: the length carry() expects.
    std::size_t previous_size() const { return previous_size_; }

    // Reserves every per-contact buffer, so that updates up to that many contacts allocate nothing.
    void reserve(std::size_t contacts);

    // Replaces the contact list. keys must be strictly increasing (sorted and unique), with
    // i < grain_count(), i < j < body_count(), a zero image for walls and past dimension D;
    // otherwise std::invalid_argument is thrown and the network is left unchanged.
    // O(old + new); no allocation once the buffers have grown.
    ContactTurnover update(std::span<const ContactKey> keys);

    // Carries a method's own per-contact array through the last update: on entry it has
    // previous_size() entries (one per contact of the previous list), on exit size() entries,
    // surviving contacts keep their value, new ones get `fresh`. Call it once per update.
    // In place, O(previous_size() + size()); allocates only if the vector's capacity must grow.
    template <class T>
    void carry(std::vector<T>& per_contact, const T& fresh) const;

    std::span<const ContactKey> keys() const { return keys_; }
    // (contacts) index of each contact in the previous list, or no_previous for a new contact.
    std::span<const std::int32_t> previous_index() const { return previous_; }
    bool is_wall_contact(std::size_t c) const { return keys_[c].j >= grains_; }

    std::span<Vec<D>> normal() { return normal_; }
    std::span<const Vec<D>> normal() const { return normal_; }
    std::span<double> gap() { return gap_; }
    std::span<const double> gap() const { return gap_; }
    std::span<Vec<D>> force() { return force_; }
    std::span<const Vec<D>> force() const { return force_; }
    std::span<Vec<D>> tangential_history() { return history_; }
    std::span<const Vec<D>> tangential_history() const { return history_; }
    std::span<ContactStatus> status() { return status_; }
    std::span<const ContactStatus> status() const { return status_; }

    // The contact graph, rebuilt on the first call after an update (O(bodies + contacts), a few
    // allocations inside Boost), then cached; the reference is valid until the next update. Not
    // safe to call from two threads at once before it is built.
    const ContactGraph& graph() const;
    bool graph_is_built() const { return graph_built_; }

  private:
    std::size_t grains_ = 0;
    std::size_t walls_ = 0;
    std::size_t previous_size_ = 0;

    std::vector<ContactKey> keys_;       // (contacts) sorted (i, j, image)
    std::vector<std::int32_t> previous_; // (contacts) index in the previous list or no_previous
    std::vector<std::int32_t> matched_;  // (contacts) the next previous_, swapped in by update
    std::vector<Vec<D>> normal_;         // (contacts × D)
    std::vector<double> gap_;            // (contacts)
    std::vector<Vec<D>> force_;          // (contacts × D)
    std::vector<Vec<D>> history_;        // (contacts × D)
    std::vector<ContactStatus> status_;  // (contacts)

    mutable ContactGraph graph_;
    mutable bool graph_built_ = false;

    // Checks keys and merges them with the current list into matched_; returns the number kept.
    std::size_t check_and_match(std::span<const ContactKey> keys);
};

// The in-place carry shared by the network's arrays and carry(): move(c, p) copies entry p of the
// previous list to entry c, fresh(c) initialises a new contact. The arrays must hold
// max(previous, current) entries during the call. See the header comment for why the two passes
// never overwrite an entry before it is read.
template <class Move, class Fresh>
void carry_in_place(std::span<const std::int32_t> previous_index, Move&& move, Fresh&& fresh) {
    const std::size_t m = previous_index.size();
    for (std::size_t c = 0; c < m; ++c) {
        const std::int32_t p = previous_index[c];
        if (p > static_cast<std::int64_t>(c)) {
            move(c, static_cast<std::size_t>(p));
        }
    }
    for (std::size_t c = m; c-- > 0;) {
        const std::int32_t p = previous_index[c];
        if (p < 0) {
            fresh(c);
        } else if (static_cast<std::size_t>(p) < c) {
            move(c, static_cast<std::size_t>(p));
        }
    }
}

template <int D>
template <class T>
void ContactNetwork<D>::carry(std::vector<T>& per_contact, const T& fresh) const {
    static_assert(!std::is_same_v<T, bool>,
                  "std::vector<bool> packs bits and has no data(): carry std::uint8_t instead");
    if (per_contact.size() != previous_size_) {
        throw std::invalid_argument(
            "ContactNetwork::carry: the array has " + std::to_string(per_contact.size()) +
            " entries, the previous contact list had " + std::to_string(previous_size_));
    }
    const std::size_t m = keys_.size();
    if (m > per_contact.size()) {
        per_contact.resize(m, fresh);
    }
    T* a = per_contact.data();
    carry_in_place(
        previous_, [a](std::size_t c, std::size_t p) { a[c] = a[p]; },
        [a, &fresh](std::size_t c) { a[c] = fresh; });
    per_contact.erase(per_contact.begin() + static_cast<std::ptrdiff_t>(m), per_contact.end());
}

// ---------------------------------------------------------------------------------------------
// Keys from the neighbour search's candidates.
//
// A grain–grain candidate has fields i, j (grains, i < j) and shift (the raw periodic shift s of
// grain j seen from grain i, three integer entries, zero past D); a grain–wall candidate has
// fields grain and wall. The neighbour search's CandidatePair and WallCandidate have exactly these
// fields; any struct with them is accepted, so this header does not depend on it.

template <class P>
concept GrainPairCandidate = requires(const P& p) {
    { p.i } -> std::convertible_to<std::uint32_t>;
    { p.j } -> std::convertible_to<std::uint32_t>;
    { p.shift[0] } -> std::convertible_to<std::int32_t>;
};

template <class W>
concept GrainWallCandidate = requires(const W& w) {
    { w.grain } -> std::convertible_to<std::uint32_t>;
    { w.wall } -> std::convertible_to<std::uint32_t>;
};

// Keeps every candidate.
struct KeepAll {
    template <class T>
    constexpr bool operator()(const T&) const {
        return true;
    }
};

// s' = s + n_i − n_j on axes 0 … D−1, zero past D: the image stored in a grain–grain key. In a
// Lees–Edwards cell whose offset has wrapped w times (core/cell.hpp), the flow-axis component
// is taken against the continuous offset: s'_0 = s_0 − s_1 w + n_i,0 − n_j,0.
template <int D, class Shift>
std::array<std::int32_t, 3> wrap_invariant_image(const Shift& shift, const ImageCount<D>& n_i,
                                                 const ImageCount<D>& n_j,
                                                 std::int64_t shear_wraps = 0) {
    std::array<std::int32_t, 3> image{};
    for (int a = 0; a < D; ++a) {
        image[a] = static_cast<std::int32_t>(shift[a]) + n_i[a] - n_j[a];
    }
    image[0] -= static_cast<std::int32_t>(static_cast<std::int64_t>(shift[1]) * shear_wraps);
    return image;
}

// The raw shift s = s' − n_i + n_j of contact `key` for the current image counters (and
// Lees–Edwards wraps w: s_0 += s_1 w), so that the branch vector is ℓ = x_j + offset(s) − x_i;
// zero for a wall contact (j ≥ image.size()).
template <int D>
ImageCount<D> contact_shift(const ContactKey& key, std::span<const ImageCount<D>> image,
                            std::int64_t shear_wraps = 0) {
    ImageCount<D> s = ImageCount<D>::Zero();
    if (key.j < image.size()) {
        for (int a = 0; a < D; ++a) {
            s[a] = key.image[a] - image[key.i][a] + image[key.j][a];
        }
        s[0] += static_cast<std::int32_t>(static_cast<std::int64_t>(s[1]) * shear_wraps);
    }
    return s;
}

// Writes into `keys` (resized, its capacity reused) the keys of the candidates that pass
// keep_pair / keep_wall, in key order: for each grain i its grain–grain contacts (j < n) come
// before its wall contacts (j = n + w), so the two sorted lists merge in one pass. The grain count
// n is image.size(). If `pairs` is sorted by (i, j, shift) and `walls` by (grain, wall), the keys
// are sorted: for a fixed pair there is one shift (the neighbour search lists (i, j) once), and
// the map to keys is a translation on the others (s ↦ s + n_i − n_j), which keeps the lexicographic
// order. ContactNetwork::update() checks that order. Throws std::invalid_argument for a candidate
// with i ≥ j, a body out of range or a nonzero shift past D. O(candidates).
template <int D, std::ranges::forward_range Pairs, std::ranges::forward_range Walls,
          class KeepPair = KeepAll, class KeepWall = KeepAll>
requires GrainPairCandidate<std::ranges::range_value_t<Pairs>> &&
    GrainWallCandidate<std::ranges::range_value_t<Walls>>
void contact_keys_from_candidates(const Pairs& pairs, const Walls& walls,
                                  std::span<const ImageCount<D>> image, std::size_t wall_count,
                                  std::vector<ContactKey>& keys, KeepPair keep_pair = {},
                                  KeepWall keep_wall = {}, std::int64_t shear_wraps = 0) {
    const std::size_t n = image.size();
    keys.clear();
    auto p = std::ranges::begin(pairs);
    const auto p_end = std::ranges::end(pairs);
    auto w = std::ranges::begin(walls);
    const auto w_end = std::ranges::end(walls);
    auto bad = [](const std::string& what) {
        throw std::invalid_argument("contact_keys_from_candidates: " + what);
    };
    while (p != p_end || w != w_end) {
        const bool take_pair = w == w_end || (p != p_end && (*p).i <= (*w).grain);
        if (take_pair) {
            const auto& c = *p;
            ++p;
            const std::uint32_t i = c.i;
            const std::uint32_t j = c.j;
            if (!(i < j) || j >= n) {
                bad("grain pair (" + std::to_string(i) + ", " + std::to_string(j) +
                    ") must have i < j < " + std::to_string(n));
            }
            for (int a = D; a < 3; ++a) {
                if (c.shift[a] != 0) {
                    bad("grain pair (" + std::to_string(i) + ", " + std::to_string(j) +
                        ") has a shift past dimension " + std::to_string(D));
                }
            }
            if (keep_pair(c)) {
                keys.push_back(ContactKey{
                    i, j, wrap_invariant_image<D>(c.shift, image[i], image[j], shear_wraps)});
            }
        } else {
            const auto& c = *w;
            ++w;
            const std::uint32_t g = c.grain;
            const std::uint32_t wall = c.wall;
            if (g >= n || wall >= wall_count) {
                bad("grain-wall pair (" + std::to_string(g) + ", wall " + std::to_string(wall) +
                    ") out of range (" + std::to_string(n) + " grains, " +
                    std::to_string(wall_count) + " walls)");
            }
            if (keep_wall(c)) {
                keys.push_back(ContactKey{g, static_cast<std::uint32_t>(n + wall),
                                          std::array<std::int32_t, 3>{}});
            }
        }
    }
}

extern template class ContactNetwork<2>;
extern template class ContactNetwork<3>;

} // namespace grains
