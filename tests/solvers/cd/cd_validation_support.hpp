#pragma once
// What the cd validation tests share (validation/cd/README.md lists the cases): loading a case's
// scene file with overrides, stepping cd one step at a time, the mechanical energy of a state,
// and a stepper that checks at every step that this energy does not increase.
//
// The energy is recomputed here from the state and the scene (½ m v² + ½ I ω² − m g·x over the
// free grains), not read from the run's series, so that the check does not trust the code under
// test.
#include "core/scene_reader.hpp"
#include "solvers/cd/contact_dynamics.hpp"

#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <string>
#include <vector>

namespace grains::cd_validation {

inline std::filesystem::path case_file(const std::string& relative) {
    return std::filesystem::path(GRAINS_SOURCE_DIR) / "validation/cd" / relative;
}

// The scene of validation/cd/<relative>, with `--set` overrides; D must be its dimension.
template <int D>
Scene<D> load(const std::string& relative, const std::vector<std::string>& overrides = {}) {
    AnyScene any = read_scene_file(case_file(relative), overrides);
    REQUIRE(dimension_of(any) == D);
    return std::get<Scene<D>>(std::move(any));
}

// The value of cd's own series `name` at the method's state (the column the run loop writes).
template <int D>
double cd_series(const ContactDynamics<D>& cd, const std::string& name) {
    const std::vector<std::string> names = cd.series_names();
    std::vector<double> values(names.size());
    cd.series_values(values);
    for (std::size_t k = 0; k < names.size(); ++k) {
        if (names[k] == name) {
            return values[k];
        }
    }
    FAIL("cd has no series " << name);
    return 0.0;
}

// One cd step from the grid point k Δt to (k + 1) Δt.
template <int D>
void step_once(ContactDynamics<D>& cd, State<D>& s) {
    cd.advance(s, static_cast<double>(cd.steps() + 1) * cd.timestep());
}

template <int D>
double spin_energy(double inertia, const Spin<D>& w) {
    if constexpr (D == 2) {
        return 0.5 * inertia * w * w;
    } else {
        return 0.5 * inertia * w.squaredNorm();
    }
}

// Kinetic energy of the free grains.
template <int D>
double kinetic_energy(const Scene<D>& scene, const State<D>& s) {
    double e = 0.0;
    for (std::size_t i = 0; i < s.size(); ++i) {
        if (!scene.grains.fixed[i]) {
            e += 0.5 * scene.grains.mass[i] * s.velocity[i].squaredNorm() +
                 spin_energy<D>(scene.grains.inertia[i], s.angular_velocity[i]);
        }
    }
    return e;
}

// Kinetic plus gravitational energy of the free grains (zero of height at the origin).
template <int D>
double mechanical_energy(const Scene<D>& scene, const State<D>& s) {
    double e = kinetic_energy(scene, s);
    for (std::size_t i = 0; i < s.size(); ++i) {
        if (!scene.grains.fixed[i]) {
            e -= scene.grains.mass[i] * scene.gravity.dot(s.position[i]);
        }
    }
    return e;
}

// Steps cd and checks after every step that the mechanical energy has not increased by more
// than round-off. The round-off allowance: E is a sum of terms of size up to `scale` (the
// largest of |m g·x| and ½ m v² over the grains, times their number), each with a relative
// error of a few ε, so 1e-14 · scale (≈ 50 ε) bounds the noise of a difference of two E.
template <int D>
class EnergyWatch {
  public:
    EnergyWatch(const Scene<D>& scene, ContactDynamics<D>& cd, State<D>& s)
        : scene_(scene), cd_(cd), s_(s), energy_(mechanical_energy(scene, s)) {}

    void step() {
        step_once(cd_, s_);
        const double e = mechanical_energy(scene_, s_);
        const double allowance = 1e-14 * scale();
        const double rise = e - energy_;
        largest_rise_ = std::max(largest_rise_, rise / scale());
        if (rise > allowance) {
            ++rises_;
            if (rises_ == 1) {
                UNSCOPED_INFO("energy rises by " << rise << " (" << rise / scale()
                                                 << " of the scale) at step " << cd_.steps());
            }
        }
        energy_ = e;
    }
    void run_until(double time) {
        while (s_.time < time - 0.5 * cd_.timestep()) {
            step();
        }
    }
    int rises() const { return rises_; }
    double largest_rise() const { return largest_rise_; } // relative to the scale
    double energy() const { return energy_; }

  private:
    double scale() const {
        double largest = 0.0;
        for (std::size_t i = 0; i < s_.size(); ++i) {
            const double m = scene_.grains.mass[i];
            largest = std::max({largest, std::abs(m * scene_.gravity.dot(s_.position[i])),
                                0.5 * m * s_.velocity[i].squaredNorm()});
        }
        return std::max(largest * static_cast<double>(s_.size()), 1e-300);
    }

    const Scene<D>& scene_;
    ContactDynamics<D>& cd_;
    State<D>& s_;
    double energy_;
    int rises_ = 0;
    double largest_rise_ = -1.0;
};

} // namespace grains::cd_validation
