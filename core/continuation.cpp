#include "core/continuation.hpp"

#include "core/errors.hpp"
#include "core/number_text.hpp"
#include "core/run_reader.hpp"

#include <cmath>

namespace grains {

std::size_t first_instant_after(double time, double duration, double interval) {
    const auto count = static_cast<std::size_t>(output_instant_count(duration, interval));
    auto k = static_cast<std::size_t>(std::max(0.0, std::floor(time / interval)));
    while (k > 0 && output_instant(k - 1, duration, interval) > time) {
        --k;
    }
    while (k < count && output_instant(k, duration, interval) <= time) {
        ++k;
    }
    return k;
}

template <int D>
Continuation<D> read_continuation(const Scene<D>& scene, const std::string& method) {
    const std::string from = "from = \"" + scene.from + "\"";
    Continuation<D> out;
    try {
        const RunReader reader(scene.from);
        if (reader.dimension() != D) {
            throw SceneError(from + ": the file holds a " + std::to_string(reader.dimension()) +
                             "D run, the scene is " + std::to_string(D) + "D");
        }
        if (reader.frame_count() == 0) {
            throw SceneError(from + ": the file holds no frame");
        }
        const std::size_t frames = reader.frame_count();
        if (scene.from_frame >= 0 && static_cast<std::size_t>(scene.from_frame) >= frames) {
            throw SceneError(from + ": from_frame = " + std::to_string(scene.from_frame) +
                             " is out of range: the file holds frames 0 to " +
                             std::to_string(frames - 1));
        }
        out.frame = scene.from_frame >= 0 ? static_cast<std::size_t>(scene.from_frame) : frames - 1;
        const std::string where = from + ", frame " + std::to_string(out.frame);
        const auto differ = [&](const std::string& what, std::size_t file, std::size_t here) {
            if (file != here) {
                throw SceneError(where + ": the file has " + std::to_string(file) + " " + what +
                                 ", the scene " + std::to_string(here) +
                                 " (a continued scene repeats the grains, walls and bodies)");
            }
        };
        differ("grains", reader.grain_count(), scene.grain_count());
        differ("walls", reader.wall_count(), scene.wall_count());
        const GrainProperties grains = reader.grain_properties();
        for (std::size_t i = 0; i < scene.grain_count(); ++i) {
            if (grains.diameter[i] != scene.grains.diameter[i]) {
                throw SceneError(where + ": grain " + std::to_string(i) + " has diameter " +
                                 six_digits(grains.diameter[i]) + " in the file, " +
                                 six_digits(scene.grains.diameter[i]) + " in the scene");
            }
        }
        out.state = reader.read_state<D>(out.frame);
        differ("rigid bodies", out.state.body_displacement.size(), scene.rigid_body_count());
        for (int a = 0; a < D; ++a) {
            const bool periodic = scene.box.defined && scene.box.periodic[a];
            if (out.state.cell.periodic[a] != periodic) {
                throw SceneError(where + ": axis " + std::to_string(a) + " is " +
                                 (out.state.cell.periodic[a] ? "" : "not ") +
                                 "periodic in the file, " + (periodic ? "" : "not ") +
                                 "periodic in the scene");
            }
        }
        if (!(out.state.time < scene.duration)) {
            throw SceneError(where + ": the frame's time " + six_digits(out.state.time) +
                             " is not before duration = " + six_digits(scene.duration) +
                             " (duration is the total simulated time: raise it to continue)");
        }
        out.history = reader.read_history(out.frame);
        if (out.history.empty()) {
            throw SceneError(where + ": the frame holds no method history (" + reader.method() +
                             " keeps none, or the file was written by a build without it)");
        }
        if (out.history.method != method) {
            throw SceneError(where + ": the history is " + out.history.method + "'s, this run is " +
                             method + "'s (a run continues with the method that wrote it)");
        }
    } catch (const RunFileError& e) {
        throw SceneError(from + ": " + e.what());
    }
    return out;
}

template Continuation<2> read_continuation<2>(const Scene<2>&, const std::string&);
template Continuation<3> read_continuation<3>(const Scene<3>&, const std::string&);

} // namespace grains
