#include "core/verlet_list.hpp"

#include "core/errors.hpp"
#include "core/number_text.hpp"

#include <algorithm>
#include <cmath>

namespace grains {

template <int D>
VerletList<D>::VerletList(const Scene<D>& scene, double skin)
    : scene_(scene), skin_(skin), network_(scene.grain_count(), scene.wall_count()) {
    moving_cell = scene.cell.moving();
    for (int code = 0; code < shift_codes; ++code) {
        offset[code] = scene.box.offset(shift_of_code(code));
        velocity_jump[code].setZero();
    }
}

template <int D>
ImageCount<D> VerletList<D>::shift_of_code(int code) {
    ImageCount<D> s;
    for (int a = 0, rest = code; a < D; ++a, rest /= 3) {
        s[a] = rest % 3 - 1;
    }
    return s;
}

template <int D>
void VerletList<D>::refresh(const State<D>& state) {
    for (int code = 0; code < shift_codes; ++code) {
        const ImageCount<D> s = shift_of_code(code);
        offset[code] = state.cell.offset(s);
        velocity_jump[code] = state.cell.velocity_jump(s);
    }
}

template <int D>
void VerletList<D>::rebuild(std::vector<Vec<D>>& position, State<D>& state) {
    const std::size_t n = position.size();
    velocity_changes.clear();
    for (std::size_t i = 0; i < n; ++i) {
        // The scene's positions are finite (the reader checks them): a non-finite one here is
        // a diverged run (a wall at 1e308 on a rigid grain), not bad input to the search.
        if (!position[i].allFinite()) {
            throw RunFailure("grain " + std::to_string(i) + " has a non-finite position at t = " +
                             six_digits(state.time) + ": the run diverged");
        }
        const Vec<D> dv = state.cell.wrap(position[i], state.image[i]);
        if (moving_cell && dv != Vec<D>::Zero()) {
            velocity_changes.push_back({static_cast<std::uint32_t>(i), dv});
        }
    }
    Box<D> box = scene_.box;
    box.lower = state.cell.lower;
    box.upper = state.cell.upper;
    search_.rebuild(box, position, scene_.grains.diameter, skin_,
                    state.cell.sheared() ? state.cell.shear_offset : 0.0);
    search_.find_wall_candidates(scene_.walls, state.wall_point, position, scene_.grains.diameter,
                                 skin_);
    const Scene<D>& scene = scene_;
    contact_keys_from_candidates<D>(
        search_.pairs(), search_.wall_candidates(), std::span<const ImageCount<D>>(state.image),
        scene_.walls.size(), keys_,
        [&scene](const CandidatePair& p) {
            return !(scene.boundary_grain(p.i) && scene.boundary_grain(p.j));
        },
        [&scene](const WallCandidate& w) { return !scene.boundary_grain(w.grain); },
        state.cell.shear_wraps);
    network_.update(keys_);
    index(state);
    reference_ = position;
    wall_reference_ = state.wall_point;
    refresh(state);
    offset_reference_ = offset;
    wraps_reference_ = state.cell.shear_wraps;
    ++rebuilds_;
}

template <int D>
void VerletList<D>::index(const State<D>& state) {
    const std::size_t n = state.size();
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
        shift[k] =
            keys[k].j < n
                ? shift_code<D>(contact_shift<D>(keys[k], state.image, state.cell.shear_wraps))
                : shift_code<D>(ImageCount<D>::Zero());
    }
}

template <int D>
void VerletList<D>::save(MethodHistory& history) const {
    const std::span<const ContactKey> keys = network_.keys();
    history.keys.assign(keys.begin(), keys.end());
    history.put("list_reference", reference_);
    history.put("list_wall_reference", wall_reference_);
    history.put<Vec<D>>("list_offset_reference", std::span<const Vec<D>>(offset_reference_));
    history.put_scalar<double>("list_wraps_reference", static_cast<double>(wraps_reference_));
    history.put_scalar<double>("list_rebuilds", static_cast<double>(rebuilds_));
}

template <int D>
void VerletList<D>::restore(const MethodHistory& history, const State<D>& state) {
    const std::size_t n = state.size();
    reference_ = history.get<Vec<D>>("list_reference", n);
    wall_reference_ = history.get<Vec<D>>("list_wall_reference", scene_.walls.size());
    const std::vector<Vec<D>> offsets =
        history.get<Vec<D>>("list_offset_reference", static_cast<std::size_t>(shift_codes));
    std::copy(offsets.begin(), offsets.end(), offset_reference_.begin());
    wraps_reference_ = history.get_scalar<std::int64_t>("list_wraps_reference");
    rebuilds_ = history.get_scalar<std::uint64_t>("list_rebuilds");
    try {
        network_.update(history.keys);
    } catch (const std::invalid_argument& e) {
        throw SceneError(std::string("the history's contact keys do not fit the scene: ") +
                         e.what());
    }
    keys_.assign(history.keys.begin(), history.keys.end());
    index(state);
    refresh(state);
}

template <int D>
bool VerletList<D>::stale(double max_grain_displacement2, const State<D>& state) const {
    const double half_skin2 = 0.25 * skin_ * skin_;
    if (moving_cell) {
        // A pair's distance changes by at most the two grains' displacements plus its image
        // offset's change δ: stale when max displacement + δ/2 > s/2.
        if (state.cell.shear_wraps != wraps_reference_) {
            return true;
        }
        double delta2 = 0.0;
        for (int code = 0; code < shift_codes; ++code) {
            delta2 = std::max(delta2, (offset[code] - offset_reference_[code]).squaredNorm());
        }
        const double reach = std::sqrt(max_grain_displacement2) + 0.5 * std::sqrt(delta2);
        return reach * reach > half_skin2 || walls_moved(state, half_skin2);
    }
    if (max_grain_displacement2 > half_skin2) {
        return true;
    }
    return walls_moved(state, half_skin2);
}

template <int D>
bool VerletList<D>::walls_moved(const State<D>& state, double half_skin2) const {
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
