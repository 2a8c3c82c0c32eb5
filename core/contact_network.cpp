#include "core/contact_network.hpp"

#include <boost/iterator/transform_iterator.hpp>

#include <algorithm>
#include <functional>
#include <sstream>
#include <utility>

namespace grains {

namespace {

// Normal and gap before the method measures them: NaN, so that reading them too early shows.
constexpr double unmeasured = std::numeric_limits<double>::quiet_NaN();

std::string describe(const ContactKey& k) {
    std::ostringstream s;
    s << "(i = " << k.i << ", j = " << k.j << ", image = [" << k.image[0] << ", " << k.image[1]
      << ", " << k.image[2] << "])";
    return s.str();
}

// The (i, j, image) order of ContactKey, written out so that the merge compares two 64-bit
// words before the image, rather than going through std::array's three-way comparison.
inline bool key_less(const ContactKey& a, const ContactKey& b) {
    const std::uint64_t pa = (std::uint64_t{a.i} << 32) | a.j;
    const std::uint64_t pb = (std::uint64_t{b.i} << 32) | b.j;
    if (pa != pb) {
        return pa < pb;
    }
    for (int d = 0; d < 3; ++d) {
        if (a.image[d] != b.image[d]) {
            return a.image[d] < b.image[d];
        }
    }
    return false;
}

inline bool key_equal(const ContactKey& a, const ContactKey& b) {
    return a.i == b.i && a.j == b.j && a.image[0] == b.image[0] && a.image[1] == b.image[1] &&
           a.image[2] == b.image[2];
}

} // namespace

template <int D>
ContactNetwork<D>::ContactNetwork(std::size_t grains, std::size_t walls)
    : grains_(grains), walls_(walls) {
    // Body indices are std::uint32_t with the largest value kept as "invalid" (core/index.hpp).
    if (grains > std::numeric_limits<std::uint32_t>::max() - 1 ||
        walls > std::numeric_limits<std::uint32_t>::max() - 1 - grains) {
        throw std::invalid_argument("ContactNetwork: " + std::to_string(grains) + " grains and " +
                                    std::to_string(walls) +
                                    " walls do not fit 32-bit body indices");
    }
}

template <int D>
void ContactNetwork<D>::reserve(std::size_t contacts) {
    keys_.reserve(contacts);
    previous_.reserve(contacts);
    matched_.reserve(contacts);
    normal_.reserve(contacts);
    gap_.reserve(contacts);
    force_.reserve(contacts);
    history_.reserve(contacts);
    status_.reserve(contacts);
}

template <int D>
std::size_t ContactNetwork<D>::check_and_match(std::span<const ContactKey> keys) {
    if (keys.size() > max_contacts) {
        throw std::invalid_argument("ContactNetwork::update: " + std::to_string(keys.size()) +
                                    " contacts, more than the " + std::to_string(max_contacts) +
                                    " a 32-bit contact index can hold");
    }
    const std::size_t m = keys.size();
    const std::size_t old_m = keys_.size();
    const auto n = static_cast<std::uint32_t>(grains_);
    const auto bodies = static_cast<std::uint32_t>(grains_ + walls_);
    auto bad = [&](std::size_t c, const std::string& what) {
        throw std::invalid_argument("ContactNetwork::update: keys[" + std::to_string(c) + "] " +
                                    describe(keys[c]) + " " + what);
    };
    // One pass checks each key and merges it with the previous list: matched_[c] is where keys[c]
    // stood before, or no_previous. Only matched_ is written, so a throw leaves the network as
    // it was.
    matched_.resize(m);
    const ContactKey* old = keys_.data();
    std::int32_t* matched = matched_.data();
    std::size_t kept = 0;
    std::size_t a = 0;
    for (std::size_t c = 0; c < m; ++c) {
        const ContactKey& k = keys[c];
        const bool wall = k.j >= n;
        const bool bad_image =
            wall ? (k.image[0] | k.image[1] | k.image[2]) != 0 : D == 2 && k.image[2] != 0;
        if (k.i >= n || k.j <= k.i || k.j >= bodies || bad_image) [[unlikely]] {
            if (k.i >= n) {
                bad(c, "has i out of range: there are " + std::to_string(grains_) + " grains");
            }
            if (k.j <= k.i || k.j >= bodies) {
                bad(c, "must have i < j < " + std::to_string(bodies) + " (grains, then walls)");
            }
            if (wall) {
                bad(c, "is a wall contact with a nonzero image");
            }
            bad(c, "has a nonzero image past dimension " + std::to_string(D));
        }
        if (c > 0 && !key_less(keys[c - 1], k)) [[unlikely]] {
            bad(c, key_equal(keys[c - 1], k)
                       ? "repeats keys[" + std::to_string(c - 1) + "]: keys must be unique"
                       : "comes before keys[" + std::to_string(c - 1) + "] " +
                             describe(keys[c - 1]) + ": keys must be sorted by (i, j, image)");
        }
        // Most contacts survive: test equality with the next old key before skipping the old
        // keys that left.
        if (a < old_m && !key_equal(old[a], k)) {
            while (a < old_m && key_less(old[a], k)) {
                ++a;
            }
        }
        if (a < old_m && key_equal(old[a], k)) {
            matched[c] = static_cast<std::int32_t>(a);
            ++a;
            ++kept;
        } else {
            matched[c] = no_previous;
        }
    }
    return kept;
}

template <int D>
ContactTurnover ContactNetwork<D>::update(std::span<const ContactKey> keys) {
    const std::size_t kept = check_and_match(keys);
    const std::size_t m = keys.size();
    const std::size_t old_m = keys_.size();
    previous_.swap(matched_);

    const ContactKey* own = keys_.data();
    const std::less<const ContactKey*> before; // a total order, also on unrelated pointers
    if (m > 0 && !before(keys.data(), own) && before(keys.data(), own + old_m)) {
        // keys is (part of) the current list, e.g. update(network.keys()): a forward copy towards
        // the front never overwrites an entry before reading it.
        const std::size_t offset = static_cast<std::size_t>(keys.data() - own);
        for (std::size_t c = 0; c < m; ++c) {
            keys_[c] = keys_[c + offset];
        }
        keys_.resize(m);
    } else {
        keys_.assign(keys.begin(), keys.end());
    }

    // The contact state is carried in place; the arrays hold max(old, new) entries meanwhile.
    const std::size_t span = std::max(m, old_m);
    force_.resize(span);
    history_.resize(span);
    status_.resize(span);
    normal_.resize(span);
    Vec<D>* force = force_.data();
    Vec<D>* history = history_.data();
    ContactStatus* status = status_.data();
    Vec<D>* normal = normal_.data();
    carry_in_place(
        previous_,
        [=](std::size_t c, std::size_t p) {
            force[c] = force[p];
            history[c] = history[p];
            status[c] = status[p];
            normal[c] = normal[p];
        },
        [=](std::size_t c) {
            force[c] = Vec<D>::Zero();
            history[c] = Vec<D>::Zero();
            status[c] = ContactStatus::open;
            normal[c] = Vec<D>::Constant(unmeasured);
        });
    force_.resize(m);
    history_.resize(m);
    status_.resize(m);
    normal_.resize(m);

    // The gap is measured anew after every update; until then it reads as NaN.
    gap_.resize(m);
    std::fill(gap_.begin(), gap_.end(), unmeasured);

    previous_size_ = old_m;
    graph_built_ = false;
    return ContactTurnover{kept, m - kept, old_m - kept};
}

namespace {

// Contact c as the graph edge (i, j): keys are sorted by i, so Boost's histogram sort by source,
// which is stable, gives edge c the index c.
struct KeyToEdge {
    std::pair<std::uint32_t, std::uint32_t> operator()(const ContactKey& k) const {
        return {k.i, k.j};
    }
};

} // namespace

template <int D>
const ContactGraph& ContactNetwork<D>::graph() const {
    if (!graph_built_) {
        const auto first = boost::make_transform_iterator(keys_.data(), KeyToEdge{});
        const auto last = boost::make_transform_iterator(keys_.data() + keys_.size(), KeyToEdge{});
        graph_ = ContactGraph(boost::edges_are_unsorted_multi_pass, first, last,
                              static_cast<std::uint32_t>(grains_ + walls_));
        graph_built_ = true;
    }
    return graph_;
}

template class ContactNetwork<2>;
template class ContactNetwork<3>;

} // namespace grains
