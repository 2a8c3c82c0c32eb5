#pragma once
// The contact-geometry stage: the formulas of core/contact_geometry.hpp applied to every
// candidate of a Verlet list, filling its network's normal() and gap() (core/contact_network.hpp),
// and the contact stress the periodic cell's drive reads from them.
//
// cd runs measure_contact_geometry() at the start of every step, before its activation test; md
// runs the same formulas inside its force loop for the touching candidates only (for the open
// pairs the test on ℓ² suffices, and their square root would be most of a dense gas's candidate
// cost: docs/architecture.md), and the whole stage when it restores a run.
#include "core/contact_geometry.hpp"
#include "core/scene.hpp"
#include "core/state.hpp"
#include "core/verlet_list.hpp"

#include <cstddef>
#include <cstdint>

namespace grains {

// A grain as the stage reads it: centre and radius.
template <int D>
struct GrainSphere {
    Vec<D> x;
    double radius;
};

// Fills list.network().normal() and gap() for every candidate of the list. sphere(i) gives grain
// i's centre and radius as a pair-like {x, radius} (md's packed grains, or the state's positions
// with the scene's radii); the image offsets are the list's (refreshed with the cell), the walls
// the state's. O(candidates), no allocation.
template <int D, class Sphere>
void measure_contact_geometry(VerletList<D>& list, const Scene<D>& scene, const State<D>& state,
                              Sphere&& sphere) {
    ContactNetwork<D>& network = list.network();
    const std::size_t n = network.grain_count();
    const std::span<const ContactKey> keys = network.keys();
    const std::span<Vec<D>> normal = network.normal();
    const std::span<double> gap = network.gap();
    for (std::size_t c = 0; c < keys.size(); ++c) {
        const std::uint32_t i = keys[c].i, j = list.body[c];
        const auto si = sphere(i);
        ContactGeometry<D> geometry;
        if (j < n) {
            const auto sj = sphere(j);
            geometry = grain_pair_geometry<D>(sj.x + list.offset[list.shift[c]] - si.x,
                                              si.radius + sj.radius);
        } else {
            geometry = grain_wall_geometry<D>(si.x, si.radius, state.wall_point[j - n],
                                              scene.walls[j - n].normal);
        }
        normal[c] = geometry.normal;
        gap[c] = geometry.gap;
    }
}

// The contact part of the diagonal of Σ_c f_c ⊗ ℓ_c over the grain–grain candidates of the list
// for which force(c, f) gives a force (returns true), with ℓ from the network's normal and gap:
// what a stress-controlled periodic cell compares with its target (core/cell.hpp). Wall contacts
// have no branch across the cell and are left out.
template <int D, class Force>
Vec<D> contact_stress_diagonal(const VerletList<D>& list, const Scene<D>& scene, Force&& force) {
    const ContactNetwork<D>& network = list.network();
    const std::size_t n = network.grain_count();
    const std::span<const ContactKey> keys = network.keys();
    const auto& d = scene.grains.diameter;
    Vec<D> sum = Vec<D>::Zero();
    Vec<D> f;
    for (std::size_t c = 0; c < keys.size(); ++c) {
        const std::uint32_t i = keys[c].i, j = list.body[c];
        if (j >= n || !force(c, f)) {
            continue;
        }
        sum += f.cwiseProduct(
            branch_vector<D>(network.normal()[c], network.gap()[c], 0.5 * d[i], 0.5 * d[j]));
    }
    return sum;
}

} // namespace grains
