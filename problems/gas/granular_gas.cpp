#include "problems/gas/granular_gas.hpp"

#include <cmath>
#include <numbers>
#include <stdexcept>

namespace grains {

namespace {

// SplitMix64 (Steele, Lea & Flood 2014): a 64-bit state, fully specified, portable.
class SplitMix64 {
  public:
    explicit SplitMix64(std::uint64_t seed) : state_(seed) {}
    std::uint64_t next() {
        std::uint64_t z = (state_ += 0x9e3779b97f4a7c15ull);
        z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
        z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
        return z ^ (z >> 31);
    }
    // Uniform in (0, 1]: 53 random bits, never 0 (Box–Muller takes its logarithm).
    double uniform() { return (static_cast<double>(next() >> 11) + 1.0) * 0x1.0p-53; }
    // Standard normal, Box–Muller (one of the pair: simpler, and fast enough here).
    double normal() {
        const double r = std::sqrt(-2.0 * std::log(uniform()));
        return r * std::cos(2.0 * std::numbers::pi * uniform());
    }

  private:
    std::uint64_t state_;
};

} // namespace

template <int D>
Scene<D> granular_gas(const GasSpec& spec) {
    const std::size_t n = spec.grains;
    if (n == 0 || !(spec.solid_fraction > 0.0) || !(spec.diameter > 0.0)) {
        throw std::invalid_argument("granular_gas: grains, solid fraction, diameter must be > 0");
    }
    const double v_grain = grain_volume<D>(spec.diameter);
    const double L = std::pow(static_cast<double>(n) * v_grain / spec.solid_fraction, 1.0 / D);
    std::size_t k = static_cast<std::size_t>(std::ceil(std::pow(static_cast<double>(n), 1.0 / D)));
    while (std::pow(static_cast<double>(k), D) < static_cast<double>(n)) {
        ++k;
    }
    const double a = L / static_cast<double>(k);
    if (!(a > spec.diameter * (1.0 + 1e-9))) {
        throw std::invalid_argument("granular_gas: solid fraction too high for the lattice");
    }
    Scene<D> scene;
    scene.duration = 1.0;
    scene.output_interval = 1.0;
    scene.seed = spec.seed;
    scene.box.defined = true;
    scene.box.lower = Vec<D>::Zero();
    scene.box.upper = Vec<D>::Constant(L);
    scene.box.periodic.fill(true);
    scene.law.restitution = 1.0;
    scene.law.friction = 0.0;

    SplitMix64 random(spec.seed);
    const double m = grain_mass<D>(spec.diameter, spec.density);
    std::vector<Vec<D>> velocity(n);
    Vec<D> mean = Vec<D>::Zero();
    for (std::size_t i = 0; i < n; ++i) {
        for (int c = 0; c < D; ++c) {
            velocity[i][c] = random.normal();
        }
        mean += velocity[i];
    }
    mean /= static_cast<double>(n);
    double sum = 0.0;
    for (Vec<D>& v : velocity) {
        v -= mean;
        sum += m * v.squaredNorm();
    }
    const double scale =
        sum > 0.0 ? std::sqrt(D * static_cast<double>(n) * spec.temperature / sum) : 0.0;
    for (std::size_t i = 0; i < n; ++i) {
        Vec<D> x;
        std::size_t rest = i;
        for (int c = 0; c < D; ++c) {
            x[c] = (static_cast<double>(rest % k) + 0.5) * a;
            rest /= k;
        }
        add_grain<D>(scene, x, scale * velocity[i], spec.diameter, spec.density);
    }
    return scene;
}

template Scene<2> granular_gas<2>(const GasSpec&);
template Scene<3> granular_gas<3>(const GasSpec&);

} // namespace grains
