#include "problems/compare/run_measures.hpp"

#include "core/frame_network.hpp"
#include "core/packing_measures.hpp"
#include "core/run_reader.hpp"
#include "core/scene_reader.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <sstream>
#include <variant>

namespace grains {

namespace {

// z* of one frame's contacts: the contact network of the frame (core/frame_network.hpp),
// force-bearing contacts by |F·n| above 10⁻⁶ of the mean, rattlers removed as
// core/packing_measures.hpp.
template <int D>
double frame_coordination(const FrameContacts<D>& c, std::size_t grains, std::size_t walls,
                          double friction) {
    if (c.size() == 0 || grains == 0) {
        return 0.0;
    }
    FrameNetwork<D> frame;
    build_frame_network<D>(c, grains, {}, walls, 1e-6, frame);
    RattlerAnalysis analysis;
    remove_rattlers<D>(frame.network, frame.bearing, default_min_contacts(D, friction), analysis);
    return analysis.coordination();
}

// The friction coefficient decides the rattler criterion: read from the scene the file keeps
// (its text and overrides); 0 for a run of a scene built in C++, which keeps no text.
double scene_friction(const RunReader& run) {
    if (run.scene_text().empty()) {
        return 0.0;
    }
    std::vector<std::string> overrides;
    std::istringstream lines(run.overrides());
    for (std::string line; std::getline(lines, line);) {
        if (!line.empty()) {
            overrides.push_back(line);
        }
    }
    const AnyScene scene = read_scene_text(run.scene_text(), run.path().string(), overrides);
    return std::visit([](const auto& s) { return s.law.friction; }, scene);
}

template <int D>
RunMeasures measure(const RunReader& run, std::size_t small_scene, double window_start) {
    RunMeasures r;
    r.method = run.method();
    r.status = run.status();
    r.dimension = D;
    r.grains = run.grain_count();
    r.frames = run.frame_count();
    const std::size_t rows = run.series_length();
    const auto last = [&](const std::string& name) {
        const std::vector<double> s = run.read_series(name);
        return rows > 0 ? s[rows - 1] : std::nan("");
    };
    if (rows > 0) {
        r.kinetic_energy = last("kinetic_energy");
        const char* axes[] = {"momentum_x", "momentum_y", "momentum_z"};
        for (int a = 0; a < D; ++a) {
            r.momentum.push_back(last(axes[a]));
        }
    }
    const std::vector<std::string>& names = run.series_names();
    if (std::find(names.begin(), names.end(), "solver_iterations") != names.end()) {
        const std::vector<double> s = run.read_series("solver_iterations");
        r.solver_iterations = std::accumulate(s.begin(), s.begin() + rows, 0.0);
    }
    if (r.frames == 0) {
        return r;
    }
    const std::size_t last_frame = r.frames - 1;
    r.final_time = run.frame_time(last_frame);
    const State<D> state = run.read_state<D>(last_frame);
    if (r.grains <= small_scene) {
        for (const Vec<D>& v : state.velocity) {
            r.velocities.emplace_back(v.data(), v.data() + D);
        }
    }
    const double t0 = window_start * r.final_time;
    r.wall_forces.assign(run.wall_count(), 0.0);
    r.wall_force_vector.assign(D, 0.0);
    std::size_t averaged = 0;
    for (std::size_t f = 1; f < r.frames; ++f) {
        if (run.frame_time(f) < t0 * (1 - 1e-12)) {
            continue;
        }
        const FrameContacts<D> c = run.read_contacts<D>(f);
        double total = 0.0, wall = 0.0;
        for (std::size_t k = 0; k < c.size(); ++k) {
            total += c.force[k].norm();
            if (c.j[k] >= r.grains) {
                const double load = c.force[k].dot(c.normal[k]);
                wall += load;
                r.wall_forces[c.j[k] - r.grains] += load;
                for (int a = 0; a < D; ++a) {
                    r.wall_force_vector[a] += c.force[k][a];
                }
            }
        }
        r.total_contact_force += total;
        r.wall_force += wall;
        ++averaged;
    }
    if (averaged > 0) {
        r.total_contact_force /= static_cast<double>(averaged);
        r.wall_force /= static_cast<double>(averaged);
        for (double& w : r.wall_forces) {
            w /= static_cast<double>(averaged);
        }
        for (double& w : r.wall_force_vector) {
            w /= static_cast<double>(averaged);
        }
    }
    const FrameContacts<D> c = run.read_contacts<D>(last_frame);
    r.contacts = c.size();
    double sum = 0.0;
    for (std::size_t k = 0; k < c.size(); ++k) {
        sum += c.force[k].norm();
    }
    r.mean_force_per_contact = c.size() > 0 ? sum / static_cast<double>(c.size()) : 0.0;
    r.coordination = frame_coordination<D>(c, r.grains, run.wall_count(), scene_friction(run));
    return r;
}

} // namespace

RunMeasures measure_run(const std::filesystem::path& file, std::size_t small_scene,
                        double window_start) {
    const RunReader run(file);
    return run.dimension() == 2 ? measure<2>(run, small_scene, window_start)
                                : measure<3>(run, small_scene, window_start);
}

} // namespace grains
