// validation/md/gas: an elastic frictionless gas in a periodic box conserves energy to the
// integration error and momentum to round-off (validation/md/gas/README.md).
//
// The energy error of velocity Verlet on the linear spring is not a steady drift: each contact
// that begins or ends between two steps (the force k_n h⁺ has a kink at h = 0) changes the
// energy by ±O((ω₀Δt)²) of the pair's normal energy, with a sign set by where the crossing falls
// between steps and a mean of zero (validation/md/collision: e_N = 1 errors of ±4.8e-4 at
// τ_c/Δt = 50.5, mean 1e-7). E(t) − E(0) is a random walk of such steps, of size
// ∝ (ω₀Δt)² √(collisions)/n. Its size at a given Δt is measured by the RMS of its increments
// over 200 windows of equal length; second order means that this RMS falls by 4 when Δt halves.
#include "tests/solvers/md/md_validation_support.hpp"

#include "core/observables.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <limits>
#include <tuple>

using namespace grains;
using namespace grains::md_validation;

namespace {

// A contact's identity in a frame: the pair and the periodic shift.
template <int D>
using ContactId = std::tuple<std::uint32_t, std::uint32_t, std::array<std::int32_t, D>>;

template <int D>
struct GasRun {
    std::uint64_t steps = 0;
    std::uint64_t collisions = 0; // contacts that begin
    double initial_energy = 0.0;
    double final_energy = 0.0;
    double largest_deviation = 0.0;    // of the energy from its initial value
    double momentum_change = 0.0;      // largest |Σ m v − Σ m v(0)|
    double momentum_scale = 0.0;       // Σ m |v(0)|
    std::vector<double> window_energy; // E at the ends of the windows (the first at t = 0)
    double drift() const { return (final_energy - initial_energy) / initial_energy; }
    // RMS of the increments of E over the first `count` windows (all: 0), relative to E(0).
    double window_rms(std::size_t count = 0) const {
        const std::size_t n = count > 0 ? count : window_energy.size() - 1;
        double sum = 0.0;
        for (std::size_t w = 1; w <= n; ++w) {
            const double d = window_energy[w] - window_energy[w - 1];
            sum += d * d;
        }
        return std::sqrt(sum / static_cast<double>(n)) / initial_energy;
    }
};

// E_k + E_el with E_el = Σ k_n h²/2 from the frame's overlaps (the linear law, no cohesion).
template <int D>
double total_energy(const Scene<D>& scene, const State<D>& s, const FrameContacts<D>& frame) {
    double elastic = 0.0;
    for (double gap : frame.gap) {
        elastic += 0.5 * scene.law.kn * gap * gap;
    }
    return kinetic_energy(scene, s) + elastic;
}

template <int D>
Vec<D> total_momentum(const Scene<D>& scene, const State<D>& s) {
    Vec<D> p = Vec<D>::Zero();
    for (std::size_t i = 0; i < s.size(); ++i) {
        p += scene.grains.mass[i] * s.velocity[i];
    }
    return p;
}

// Runs the gas for `duration`, counting the contacts that begin at each step and recording E at
// the ends of `windows` windows of equal length.
template <int D>
GasRun<D> run_gas(const Scene<D>& scene, double duration, int windows = 1) {
    MolecularDynamics<D> md(scene);
    State<D> s = scene.initial;
    md.start(s);
    GasRun<D> r;
    FrameContacts<D> frame;
    md.contacts(s, frame);
    std::vector<ContactId<D>> previous, current;
    auto ids = [&](std::vector<ContactId<D>>& out) {
        out.clear();
        for (std::size_t c = 0; c < frame.size(); ++c) {
            out.emplace_back(frame.i[c], frame.j[c], frame.shift[c]);
        }
        std::sort(out.begin(), out.end());
    };
    ids(previous);
    r.initial_energy = total_energy(scene, s, frame);
    const Vec<D> p0 = total_momentum(scene, s);
    for (std::size_t i = 0; i < s.size(); ++i) {
        r.momentum_scale += scene.grains.mass[i] * s.velocity[i].norm();
    }
    const double dt = md.model().timestep;
    const auto steps = static_cast<std::uint64_t>(std::llround(duration / dt));
    r.window_energy.push_back(r.initial_energy);
    for (std::uint64_t k = 0; k < steps; ++k) {
        step_once(md, s);
        md.contacts(s, frame);
        ids(current);
        std::vector<ContactId<D>> begun;
        std::set_difference(current.begin(), current.end(), previous.begin(), previous.end(),
                            std::back_inserter(begun));
        r.collisions += begun.size();
        std::swap(previous, current);
        const double e = total_energy(scene, s, frame);
        r.largest_deviation = std::max(r.largest_deviation, std::abs(e - r.initial_energy));
        r.final_energy = e;
        r.momentum_change = std::max(r.momentum_change, (total_momentum(scene, s) - p0).norm());
        if ((k + 1) * static_cast<std::uint64_t>(windows) / steps !=
            k * static_cast<std::uint64_t>(windows) / steps) {
            r.window_energy.push_back(e);
        }
    }
    r.steps = steps;
    return r;
}

constexpr int windows = 200;

// Momentum. Each contact's force is applied as +f to j and −f to i, so Σ m v changes only by
// the rounding of the updates: a kick v ← v + (Δt/2m) F rounds each m v_i by ≤ ε m |v_i| (and
// the product (Δt/2m) F · m by ≤ ε |F Δt/2|, smaller than that here), two kicks a step. In the
// worst case, every rounding in the same direction: |ΔΣ m v| ≤ 4 ε Σ m|v| a step; the bound
// asserted is twice that, 8 ε Σ m|v| × steps ≈ 1.8e-15 Σ m|v| × steps (Σ m|v| is not
// conserved; it moves by tens of per cent at most as energy passes between grains). Measured:
// ≈ 1e-20 Σ m|v| a step, rounding errors cancelling at random.
template <int D>
void check_momentum(const GasRun<D>& r) {
    const double bound = 8.0 * std::numeric_limits<double>::epsilon() *
                         static_cast<double>(r.steps) * r.momentum_scale;
    INFO("|ΔΣ m v| = " << r.momentum_change << ", bound " << bound);
    CHECK(r.momentum_change <= bound);
}

// Drift over at least 1e4 collisions at the default time step below 1e-4 (the issue's
// criterion; with 1936 disks or 1728 spheres the random walk's expected size is ≈ 3e-5, see
// the README for its dependence on the number of grains), and the window RMS falling by 4 when
// Δt halves, over the first half of the run (200 windows of duration/400 at both time steps,
// which keeps the test short). Band [3.2, 4.8]: the RMS over 200 windows has a relative
// sampling error of ≈ 1/√(2·200) = 5 %, the ratio of two of them ≈ 7 %, and the next order
// adds O(ω₀Δt) ≈ 6 %: 4 × (1 ± 0.2) covers three standard deviations and that term; first
// order (2) and third order (8) fall outside.
template <int D>
void check_gas(const std::string& file) {
    const Scene<D> coarse_scene = load<D>(file);
    const Scene<D> fine_scene = load<D>(file, {"md.timestep_fraction=0.01"});
    const GasRun<D> coarse = run_gas(coarse_scene, coarse_scene.duration, 2 * windows);
    const GasRun<D> fine = run_gas(fine_scene, 0.5 * fine_scene.duration, windows);
    const double ratio = coarse.window_rms(windows) / fine.window_rms();
    INFO(file << ": " << coarse.collisions << " collisions, drift " << coarse.drift()
              << ", largest deviation " << coarse.largest_deviation / coarse.initial_energy
              << "; window RMS " << coarse.window_rms(windows) << " (τ_c/50), " << fine.window_rms()
              << " (τ_c/100), ratio " << ratio);
    CHECK(coarse.collisions >= 10000);
    CHECK(std::abs(coarse.drift()) < 1e-4);
    CHECK(coarse.largest_deviation < 1e-4 * coarse.initial_energy);
    CHECK(ratio > 3.2);
    CHECK(ratio < 4.8);
    check_momentum(coarse);
    check_momentum(fine);
}

} // namespace

TEST_CASE("md gas: energy conserved to the second-order integration error, momentum to "
          "round-off (2D)",
          "[solvers][md][validation]") {
    check_gas<2>("gas/gas_2d.toml");
}

TEST_CASE("md gas: energy conserved to the second-order integration error, momentum to "
          "round-off (3D)",
          "[solvers][md][validation]") {
    check_gas<3>("gas/gas_3d.toml");
}

// The same ratio one halving further (τ_c/100 → τ_c/200), and the figures of the README's table.
TEST_CASE("md gas: second order from tau_c/100 to tau_c/200 (long)", "[.][long][md]") {
    auto one = [&]<int D>(const std::string& file) {
        double previous = 0.0;
        for (double fraction : {0.02, 0.01, 0.005}) {
            const Scene<D> scene =
                load<D>(file, {"md.timestep_fraction=" + std::to_string(fraction)});
            const GasRun<D> r = run_gas(scene, scene.duration, windows);
            std::printf("%s Δt = τ_c × %.3f: %llu collisions, drift %+.2e, largest deviation "
                        "%.2e, window RMS %.2e, ratio %.2f\n",
                        file.c_str(), fraction, static_cast<unsigned long long>(r.collisions),
                        r.drift(), r.largest_deviation / r.initial_energy, r.window_rms(),
                        previous / r.window_rms());
            if (fraction < 0.01) {
                CHECK(previous / r.window_rms() > 3.2);
                CHECK(previous / r.window_rms() < 4.8);
            }
            previous = r.window_rms();
            check_momentum(r);
        }
    };
    one.template operator()<2>("gas/gas_2d.toml");
    one.template operator()<3>("gas/gas_3d.toml");
}
