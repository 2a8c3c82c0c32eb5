// EdEngine::renumber: the engine's grains put in the order of their cells along a Morton
// (Z-order) curve, so that grains close in space are close in memory.
//
// Why: a prediction reads the flight records and counters of the 10–30 grains around a grain,
// a list rebuild their lists and centres. In the scene's order (a lattice, say) the grains
// around one are n^{1/3} and n^{2/3} apart in index along two of the three axes, every record a
// separate cache line and, past 10⁵ grains, a separate page: the cost per event grows with n
// though the work does not (docs/performance.md, "ed: collisions per second").
//
// The order: the key of a grain is the Morton code of its cell's coordinates
// (CellGrid::morton_key), ties by the scene's index. Grains diffuse: the
// engine renumbers again every model.renumber_interval events (an O(n log n) sort and O(n K)
// moves, against the ~n·renumber_every events in between).
//
// What changes is only where each grain's data sit: every per-grain array is permuted, the
// grains named inside the engine's structures (partners of events, last partners, list entries,
// cell lists, calendar entries) are renamed. No position, velocity or clock is touched; the
// calendar keeps each grain's rank (its scene index) as tie-break. The trajectory does not
// depend on the numbering (the tests check it bit for bit).
#include "solvers/ed/ed_engine.hpp"

#include <algorithm>
#include <cstdint>
#include <vector>

namespace grains::ed {

namespace {

// Grain k becomes grain k' where old_of_new[k'] = k: v[k'] = v_old[old_of_new[k']].
template <class V>
void gather(V& v, const std::vector<std::uint32_t>& old_of_new) {
    V out(v.size());
    for (std::size_t k = 0; k < out.size(); ++k) {
        out[k] = v[old_of_new[k]];
    }
    v.swap(out);
}

} // namespace

template <int D>
void EdEngine<D>::renumber() {
    const std::size_t n = n_;
    struct Key {
        std::uint64_t curve;
        std::uint32_t rank; // scene index
        std::uint32_t grain;
    };
    std::vector<Key> keys(n);
    for (std::uint32_t k = 0; k < n; ++k) {
        keys[k] = {grid_.morton_key(grid_.cell(k)), scene_index_[k], k};
    }
    std::sort(keys.begin(), keys.end(), [](const Key& a, const Key& b) {
        return a.curve < b.curve || (a.curve == b.curve && a.rank < b.rank);
    });
    std::vector<std::uint32_t> old_of_new(n), new_of_old(n);
    for (std::uint32_t k = 0; k < n; ++k) {
        old_of_new[k] = keys[k].grain;
        new_of_old[keys[k].grain] = k;
    }

    gather(flight_, old_of_new);
    gather(counter_, old_of_new);
    gather(event_, old_of_new);
    gather(spin_, old_of_new);
    gather(orientation_, old_of_new);
    gather(orientation_time_, old_of_new);
    gather(inverse_mass_, old_of_new);
    gather(inverse_inertia_, old_of_new);
    gather(mass_, old_of_new);
    gather(fixed_, old_of_new);
    gather(image_, old_of_new);
    gather(last_collision_, old_of_new);
    gather(block_start_, old_of_new);
    gather(last_partner_, old_of_new);
    gather(boundary_acceleration_, old_of_new);
    gather(body_of_, old_of_new);
    gather(arm_, old_of_new);
    gather(scene_index_, old_of_new);
    for (Event& e : event_) {
        if (e.kind == EventKind::grain) {
            e.partner = new_of_old[e.partner];
        }
    }
    for (std::uint32_t& b : last_partner_) {
        if (b < n) {
            b = new_of_old[b];
        }
    }
    for (std::uint32_t k = 0; k < n; ++k) {
        slot_[scene_index_[k]] = k;
    }
    grid_.renumber(old_of_new);
    if (model_.lists) {
        gather(centre_, old_of_new);
        lists_.renumber(old_of_new, new_of_old);
    }
    calendar_.relabel(new_of_old);
    ++renumberings_;
}

template void EdEngine<2>::renumber();
template void EdEngine<3>::renumber();

} // namespace grains::ed
