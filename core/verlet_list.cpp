#include "core/verlet_list.hpp"

#include "core/errors.hpp"
#include "core/number_text.hpp"

namespace grains {

template <int D>
VerletList<D>::VerletList(const Scene<D>& scene, double skin)
    : scene_(scene), skin_(skin), network_(scene.grain_count(), scene.wall_count()) {
    for (int code = 0; code < shift_codes; ++code) {
        ImageCount<D> s;
        for (int a = 0, rest = code; a < D; ++a, rest /= 3) {
            s[a] = rest % 3 - 1;
        }
        offset[code] = scene.box.offset(s);
    }
}

template <int D>
void VerletList<D>::rebuild(std::vector<Vec<D>>& position, State<D>& state) {
    const std::size_t n = position.size();
    for (std::size_t i = 0; i < n; ++i) {
        // The scene's positions are finite (the reader checks them): a non-finite one here is
        // a diverged run (a wall at 1e308 on a rigid grain), not bad input to the search.
        if (!position[i].allFinite()) {
            throw RunFailure("grain " + std::to_string(i) + " has a non-finite position at t = " +
                             six_digits(state.time) + ": the run diverged");
        }
        scene_.box.wrap(position[i], state.image[i]);
    }
    search_.rebuild(scene_.box, position, scene_.grains.diameter, skin_);
    search_.find_wall_candidates(scene_.walls, state.wall_point, position, scene_.grains.diameter,
                                 skin_);
    const Scene<D>& scene = scene_;
    contact_keys_from_candidates<D>(
        search_.pairs(), search_.wall_candidates(), std::span<const ImageCount<D>>(state.image),
        scene_.walls.size(), keys_,
        [&scene](const CandidatePair& p) {
            return !(scene.boundary_grain(p.i) && scene.boundary_grain(p.j));
        },
        [&scene](const WallCandidate& w) { return !scene.boundary_grain(w.grain); });
    network_.update(keys_);

    const std::span<const ContactKey> keys = network_.keys();
    const std::size_t m = keys.size();
    first.assign(n + 1, 0);
    j_first.assign(n + 1, 0);
    for (const ContactKey& k : keys) {
        ++first[k.i + 1];
        if (k.j < n) {
            ++j_first[k.j + 1];
        }
    }
    for (std::size_t i = 0; i < n; ++i) {
        first[i + 1] += first[i];
        j_first[i + 1] += j_first[i];
    }
    j_contacts.resize(j_first[n]);
    body.assign(j_first.begin(), j_first.end() - 1); // cursors, before holding the bodies
    for (std::size_t k = 0; k < m; ++k) {
        if (keys[k].j < n) {
            j_contacts[body[keys[k].j]++] = static_cast<std::uint32_t>(k);
        }
    }
    body.resize(m);
    shift.resize(m);
    for (std::size_t k = 0; k < m; ++k) {
        body[k] = keys[k].j;
        shift[k] = keys[k].j < n ? shift_code<D>(contact_shift<D>(keys[k], state.image))
                                 : shift_code<D>(ImageCount<D>::Zero());
    }
    reference_ = position;
    wall_reference_ = state.wall_point;
    ++rebuilds_;
}

template <int D>
bool VerletList<D>::stale(double max_grain_displacement2, const State<D>& state) const {
    const double half_skin2 = 0.25 * skin_ * skin_;
    if (max_grain_displacement2 > half_skin2) {
        return true;
    }
    for (std::size_t w = 0; w < wall_reference_.size(); ++w) {
        if ((state.wall_point[w] - wall_reference_[w]).squaredNorm() > half_skin2) {
            return true;
        }
    }
    return false;
}

template class VerletList<2>;
template class VerletList<3>;

} // namespace grains
