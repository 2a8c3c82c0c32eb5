#pragma once
// The contacts of one output frame, as methods report them and the HDF5 writer stores them
// (docs/output.md): structure of arrays, one entry per contact. Optional fields stay empty when
// a method does not have them.
//
// Conventions: i is a grain; j a body (a grain, or n + w for wall w); the branch vector is
// x_j + shift ⊙ L − x_i; normal is the unit vector from i towards j; force is the force exerted
// by i on j, so that a repulsive contact has force · normal > 0.
#include "core/contact_network.hpp"
#include "core/space.hpp"
#include "core/state.hpp"

#include <array>
#include <cstdint>
#include <vector>

namespace grains {

template <int D>
struct FrameContacts {
    std::vector<std::uint32_t> i;                   // (m) grain
    std::vector<std::uint32_t> j;                   // (m) body
    std::vector<std::array<std::int32_t, D>> shift; // (m × D) raw periodic shift
    std::vector<Vec<D>> normal;                     // (m × D)
    std::vector<Vec<D>> force;                      // (m × D)
    std::vector<double> gap;                        // (m) optional: < 0 is an overlap
    std::vector<std::uint8_t> status;               // (m) optional: 0 open, 1 sticking, 2 sliding
    // (m × D) optional: the force of the method's last step, when `force` is a mean over the
    // output interval (cd: impulses / T); zero for a contact that bore no force at that step.
    // The contact network (force-bearing contacts, z, rattlers, mobilisation, fabric) is the
    // last step's; the stress is the interval mean's (docs/theory/measurements.md).
    std::vector<Vec<D>> last_step_force;
    // False when the method kept only part of the contacts it had (ed: the last
    // frame_collisions collisions of an interval): sums over the list are then not the total,
    // and the measurements that need them are NaN (docs/theory/measurements.md).
    bool complete = true;
    // True when `force` is a mean over the output interval (cd's impulses, ed's momentum
    // transfers, each divided by the interval), not the force at the instant (md): the
    // profiles averaged over the interval take such contacts' stress as it is.
    bool interval_mean = false;

    std::size_t size() const { return i.size(); }
    void clear() {
        i.clear();
        j.clear();
        shift.clear();
        normal.clear();
        force.clear();
        gap.clear();
        status.clear();
        last_step_force.clear();
        complete = true;
        interval_mean = false;
    }
    // The forces the contact network is built from: the last step's when the method has them.
    const std::vector<Vec<D>>& network_force() const {
        return last_step_force.empty() ? force : last_step_force;
    }
};

// Appends contact `key`'s bodies and raw periodic shift (contact_shift, core/contact_network.hpp)
// in `state`'s image counters and Lees–Edwards wraps: the identity part of a frame's entry,
// before the method adds its normal, force and the rest.
template <int D>
void append_contact_identity(FrameContacts<D>& out, const ContactKey& key, const State<D>& state) {
    out.i.push_back(key.i);
    out.j.push_back(key.j);
    const ImageCount<D> s = contact_shift<D>(key, state.image, state.cell.shear_wraps);
    std::array<std::int32_t, D> shift{};
    for (int a = 0; a < D; ++a) {
        shift[a] = s[a];
    }
    out.shift.push_back(shift);
}

} // namespace grains
