#pragma once
// Deterministic scenes, states and contacts for the run-file tests. Every value is a hash of
// (frame, grain, component), so that a forked writer and the parent that checks its file agree
// bit for bit without sharing memory, and every bit of the mantissas is exercised.
#include "core/frame_contacts.hpp"
#include "core/scene.hpp"
#include "core/state.hpp"

#include <cstdint>
#include <cstring>
#include <filesystem>
#include <string>
#include <vector>

#include <unistd.h>

namespace grains::test {

// splitmix64: a bijective mixer, good enough to make unrelated-looking values.
inline std::uint64_t mix(std::uint64_t x) {
    x += 0x9e3779b97f4a7c15ull;
    x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ull;
    x = (x ^ (x >> 27)) * 0x94d049bb133111ebull;
    return x ^ (x >> 31);
}

inline std::uint64_t key(std::uint64_t a, std::uint64_t b, std::uint64_t c = 0) {
    return mix(mix(mix(a) ^ b) ^ c);
}

// Uniform in [lo, hi) with all 52 mantissa bits random.
inline double uniform(std::uint64_t k, double lo, double hi) {
    return lo + (hi - lo) * static_cast<double>(k >> 11) * 0x1.0p-53;
}

// A scene of `grains` grains in a box [0, 10)^D (periodic on axis 0 when asked) with `walls`
// walls, and a scene text to store.
template <int D>
Scene<D> run_scene(std::size_t grains, std::size_t walls, bool periodic) {
    Scene<D> scene;
    scene.duration = 1.0;
    scene.output_interval = 0.01;
    scene.seed = 0xfeedbeefcafe1234ull;
    scene.source_name = "test.toml";
    scene.source_text = "dimension = " + std::to_string(D) +
                        "\n# grains = " + std::to_string(grains) + "\n# é, ü: UTF-8 survives\n";
    for (std::size_t g = 0; g < grains; ++g) {
        Vec<D> x;
        for (int a = 0; a < D; ++a) {
            x[a] = uniform(key(1, g, a), 0.0, 10.0);
        }
        add_grain<D>(scene, x, Vec<D>::Zero(), uniform(key(2, g), 0.5, 1.5),
                     uniform(key(3, g), 1.0, 3.0), zero_spin<D>(), identity_orientation<D>(),
                     /*fixed=*/g % 7 == 3);
    }
    for (std::size_t w = 0; w < walls; ++w) {
        Wall<D> wall;
        wall.point = Vec<D>::Constant(static_cast<double>(w));
        wall.normal = Vec<D>::Unit(static_cast<int>(w % D));
        wall.velocity = Vec<D>::Constant(0.25 * static_cast<double>(w));
        scene.walls.push_back(wall);
    }
    scene.initial.wall_point.assign(walls, Vec<D>::Zero());
    scene.box.defined = true;
    scene.box.lower = Vec<D>::Zero();
    scene.box.upper = Vec<D>::Constant(10.0);
    scene.box.periodic[0] = periodic;
    return scene;
}

template <int D>
State<D> run_state(std::size_t grains, std::size_t walls, std::size_t frame) {
    State<D> s;
    s.resize(grains, walls);
    s.time = 0.01 * static_cast<double>(frame) + uniform(key(10, frame), 0.0, 1e-6);
    for (std::size_t g = 0; g < grains; ++g) {
        for (int a = 0; a < D; ++a) {
            s.position[g][a] = uniform(key(11, frame, g * 8 + a), 0.0, 10.0);
            s.velocity[g][a] = uniform(key(12, frame, g * 8 + a), -1.0, 1.0);
            s.image[g][a] = static_cast<std::int32_t>(key(13, frame, g * 8 + a) % 7) - 3;
        }
        if constexpr (D == 2) {
            s.angular_velocity[g] = uniform(key(14, frame, g), -5.0, 5.0);
            s.orientation[g] = uniform(key(15, frame, g), -100.0, 100.0);
        } else {
            for (int a = 0; a < 3; ++a) {
                s.angular_velocity[g][a] = uniform(key(14, frame, g * 8 + a), -5.0, 5.0);
            }
            s.orientation[g] = Eigen::Quaterniond(uniform(key(15, frame, g * 8), -1, 1),
                                                  uniform(key(15, frame, g * 8 + 1), -1, 1),
                                                  uniform(key(15, frame, g * 8 + 2), -1, 1),
                                                  uniform(key(15, frame, g * 8 + 3), -1, 1))
                                   .normalized();
        }
    }
    for (std::size_t w = 0; w < walls; ++w) {
        for (int a = 0; a < D; ++a) {
            s.wall_point[w][a] = uniform(key(16, frame, w * 8 + a), -1.0, 1.0);
        }
    }
    return s;
}

// About two contacts a grain, none at every fifth frame; gap and status only when asked.
template <int D>
FrameContacts<D> run_contacts(std::size_t grains, std::size_t walls, std::size_t frame,
                              bool optional_fields) {
    FrameContacts<D> c;
    const std::size_t m = grains == 0 || frame % 5 == 4 ? 0 : 2 * grains + frame % 3;
    for (std::size_t k = 0; k < m; ++k) {
        const std::uint64_t h = key(20, frame, k);
        c.i.push_back(static_cast<std::uint32_t>(h % grains));
        c.j.push_back(static_cast<std::uint32_t>((h >> 20) % (grains + walls)));
        std::array<std::int32_t, D> shift{};
        shift[0] = static_cast<std::int32_t>((h >> 40) % 3) - 1;
        c.shift.push_back(shift);
        Vec<D> n;
        Vec<D> f;
        for (int a = 0; a < D; ++a) {
            n[a] = uniform(key(21, frame, k * 8 + a), -1.0, 1.0);
            f[a] = uniform(key(22, frame, k * 8 + a), -1e3, 1e3);
        }
        c.normal.push_back(n.normalized());
        c.force.push_back(f);
        if (optional_fields) {
            c.gap.push_back(uniform(key(23, frame, k), -1e-3, 1e-3));
            c.status.push_back(static_cast<std::uint8_t>(h % 3));
        }
    }
    return c;
}

inline std::vector<std::string> run_series_names() {
    return {"kinetic_energy", "contacts"};
}

inline std::vector<double> run_series_values(std::size_t row) {
    return {uniform(key(30, row), 0.0, 1.0), static_cast<double>(row % 17)};
}

inline double run_series_time(std::size_t row) {
    return 0.01 * static_cast<double>(row) + uniform(key(10, row), 0.0, 1e-6);
}

template <class T>
bool same_bytes(const std::vector<T>& a, const std::vector<T>& b) {
    return a.size() == b.size() &&
           (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(T)) == 0);
}

template <int D>
bool identical(const State<D>& a, const State<D>& b) {
    bool orientation_same = a.orientation.size() == b.orientation.size();
    for (std::size_t g = 0; orientation_same && g < a.orientation.size(); ++g) {
        if constexpr (D == 2) {
            orientation_same = std::memcmp(&a.orientation[g], &b.orientation[g], 8) == 0;
        } else {
            orientation_same = std::memcmp(a.orientation[g].coeffs().data(),
                                           b.orientation[g].coeffs().data(), 32) == 0;
        }
    }
    return std::memcmp(&a.time, &b.time, sizeof(double)) == 0 &&
           same_bytes(a.position, b.position) && same_bytes(a.velocity, b.velocity) &&
           same_bytes(a.angular_velocity, b.angular_velocity) && orientation_same &&
           same_bytes(a.image, b.image) && same_bytes(a.wall_point, b.wall_point);
}

template <int D>
bool identical(const FrameContacts<D>& a, const FrameContacts<D>& b) {
    return same_bytes(a.i, b.i) && same_bytes(a.j, b.j) && same_bytes(a.shift, b.shift) &&
           same_bytes(a.normal, b.normal) && same_bytes(a.force, b.force) &&
           same_bytes(a.gap, b.gap) && same_bytes(a.status, b.status);
}

// A fresh, empty folder for one test, removed by the destructor.
class ScratchFolder {
  public:
    explicit ScratchFolder(const std::string& name)
        : path_(std::filesystem::temp_directory_path() /
                ("grains_" + name + "_" + std::to_string(getpid()))) {
        std::filesystem::remove_all(path_);
        std::filesystem::create_directories(path_);
    }
    ~ScratchFolder() {
        std::error_code ignored;
        std::filesystem::remove_all(path_, ignored);
    }
    ScratchFolder(const ScratchFolder&) = delete;
    ScratchFolder& operator=(const ScratchFolder&) = delete;

    const std::filesystem::path& path() const { return path_; }
    std::filesystem::path operator/(const std::string& file) const { return path_ / file; }

  private:
    std::filesystem::path path_;
};

} // namespace grains::test
