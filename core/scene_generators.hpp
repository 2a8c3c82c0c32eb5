#pragma once
// Grain generators of the scene file: the [[generate]] tables (docs/scene-file.md), read after
// the explicit [[grain]]s and turned into ordinary grains (and, for rough walls, rigid bodies)
// of the Scene<D>, so that every method sees a scene of listed grains.
//
//   kind = "random"      random sequential addition (RSA) of polydisperse grains in a region
//   kind = "lattice"     square / hexagonal (2D), cubic / fcc (3D) sites, optionally perturbed
//   kind = "rough_wall"  a line (2D) or layer (3D) of grains glued into a [[body]]
//
// Every random choice is drawn from std::mt19937_64 (its output sequence is fixed by the C++
// standard) seeded from the scene's `seed` and the generator's index, converted to doubles by
// (x >> 11) · 2⁻⁵³ and used with correctly rounded arithmetic only (+, ×, /, √): the same file
// gives the same grains, bit for bit, on any machine.
#include "core/scene.hpp"
#include "core/toml_fields.hpp"

#include <toml++/toml.h>

#include <cstdint>
#include <random>
#include <string>
#include <string_view>

namespace grains {

// The stream of random numbers of generator `stream` of a scene of seed `seed`.
class SceneRandom {
  public:
    SceneRandom(std::uint64_t seed, std::uint64_t stream);
    // Uniform in [0, 1): the top 53 bits of one draw.
    double uniform() { return static_cast<double>(engine_() >> 11) * 0x1.0p-53; }
    // Approximately standard normal: the sum of 12 uniforms minus 6 (Irwin–Hall; mean 0,
    // variance 1, bounded by ±6), arithmetic only, so that it is the same on every machine.
    double normal();

  private:
    std::mt19937_64 engine_;
};

// Reads the [[generate]] tables (null: none) in file order and appends their grains, bodies and
// reports (Scene::generated) to `scene`. Throws SceneError naming the table, its index and the
// key.
template <int D>
void read_generators(Scene<D>& scene, const toml::array* tables, const std::string& path,
                     std::string_view text);

// The drive keys of a [[body]] (control, velocity, velocity_schedule, force, servo_gain, mass),
// shared by rough walls; defined with the [[body]] reader in core/scene_reader.cpp.
template <int D>
Body<D> read_body_drive(TomlFields& f);

extern template void read_generators<2>(Scene<2>&, const toml::array*, const std::string&,
                                        std::string_view);
extern template void read_generators<3>(Scene<3>&, const toml::array*, const std::string&,
                                        std::string_view);
extern template Body<2> read_body_drive<2>(TomlFields&);
extern template Body<3> read_body_drive<3>(TomlFields&);

} // namespace grains
