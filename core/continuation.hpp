#pragma once
// A run continued from a frame of another (`from = "run.h5"`, `from_frame = K`;
// docs/scene-file.md): the frame's state and the method's history, read and checked against the
// scene.
//
// The scene repeats the grains, walls, bodies and cell of the run it continues (its own file,
// usually the same scene with `from` added): the grains' count and diameters, the walls' and
// bodies' counts, the cell's periodic axes must match the file's, and the method must be the
// one that wrote the history. The frame gives everything that evolves: positions, velocities,
// spins, orientations, image counters, the boundary's state, the cell, the time, and the
// method's history. Any mismatch, and a bad `from` (missing file, not a run file, frame out of
// range, another dimension, a frame at or past the duration) is a SceneError naming the file
// and the frame.
#include "core/method_history.hpp"
#include "core/scene.hpp"
#include "core/state.hpp"

#include <cstddef>

namespace grains {

template <int D>
struct Continuation {
    State<D> state;
    MethodHistory history;
    std::size_t frame = 0;
};

// Reads scene.from's frame scene.from_frame (its last when −1) for `method`.
template <int D>
Continuation<D> read_continuation(const Scene<D>& scene, const std::string& method);

// The index k of the first output instant t_k after `time` (core/scene.hpp output_instant).
std::size_t first_instant_after(double time, double duration, double interval);

extern template Continuation<2> read_continuation<2>(const Scene<2>&, const std::string&);
extern template Continuation<3> read_continuation<3>(const Scene<3>&, const std::string&);

} // namespace grains
