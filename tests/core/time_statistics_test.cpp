// Blocking error bars and MSER-5 against series whose answers are known: white noise, a
// first-order autoregressive process (the variance of its mean in closed form), a decaying
// transient, and a drift.
#include "core/time_statistics.hpp"

#include <catch2/catch.hpp>

#include <cmath>
#include <cstdint>
#include <vector>

using namespace grains;

namespace {

// Standard normal deviates from splitmix64 and Box–Muller: the same numbers on every platform.
class NormalDeviates {
  public:
    // Distinct seeds start far apart on the generator's sequence (it steps by the golden ratio).
    explicit NormalDeviates(std::uint64_t seed) : x_(seed * 0xd1b54a32d192ed03ULL) {}
    double operator()() {
        const double u1 = 1.0 - uniform(); // (0, 1]
        const double u2 = uniform();
        return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * M_PI * u2);
    }

  private:
    double uniform() {
        std::uint64_t z = (x_ += 0x9e3779b97f4a7c15ULL);
        z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
        z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
        return static_cast<double>((z ^ (z >> 31)) >> 11) * 0x1p-53;
    }
    std::uint64_t x_;
};

// x_{k+1} = φ x_k + √(1 − φ²) ε_k, stationary from x_0 ~ N(0, 1): unit variance, ρ_t = φ^t.
std::vector<double> ar1(std::size_t n, double phi, std::uint64_t seed) {
    NormalDeviates normal(seed);
    std::vector<double> x(n);
    x[0] = normal();
    const double c = std::sqrt(1.0 - phi * phi);
    for (std::size_t k = 1; k < n; ++k) {
        x[k] = phi * x[k - 1] + c * normal();
    }
    return x;
}

// Var(x̄) of n samples of that process: (1/n) [(1 + φ)/(1 − φ) − 2 φ (1 − φⁿ)/(n (1 − φ)²)].
double ar1_mean_variance(std::size_t n, double phi) {
    const double m = static_cast<double>(n);
    return ((1 + phi) / (1 - phi) -
            2 * phi * (1 - std::pow(phi, m)) / (m * (1 - phi) * (1 - phi))) /
           m;
}

} // namespace

TEST_CASE("blocking: white noise keeps the plain standard error", "[core][statistics]") {
    NormalDeviates normal(3);
    std::vector<double> x(1 << 14);
    for (double& v : x) {
        v = 2.0 + 0.5 * normal();
    }
    const BlockedMean b = blocked_mean(x);
    CHECK(b.converged);
    CHECK(b.samples == x.size());
    // σ/√n = 0.5/128; the estimate from n_k blocks has a relative spread √(1/(2(n_k − 1))),
    // under 4 % for the levels a white series passes at (n_k ≥ 512).
    CHECK(b.standard_error == Approx(0.5 / 128).epsilon(0.1));
    CHECK(b.correlation_time == Approx(0.5).epsilon(0.2));
    CHECK(std::abs(b.mean - 2.0) < 4 * 0.5 / 128);
}

TEST_CASE("blocking: the error bar of a correlated series is the closed form's",
          "[core][statistics]") {
    // φ = 0.95: τ_int = ½ (1 + φ)/(1 − φ) = 19.5 samples, the plain error is 6.2 times too small.
    const double phi = 0.95;
    const std::size_t n = 1 << 16;
    const double exact = std::sqrt(ar1_mean_variance(n, phi));
    double sum_z2 = 0.0;
    const int replicas = 40;
    for (int r = 0; r < replicas; ++r) {
        const std::vector<double> x = ar1(n, phi, 100 + static_cast<std::uint64_t>(r));
        const BlockedMean b = blocked_mean(x);
        INFO("replica " << r << ": level " << b.level << ", error " << b.standard_error
                        << " against " << exact);
        CHECK(b.converged);
        // One series' estimate: the spread √(1/(2(n_k − 1))) at the level chosen (blocks of
        // 2⁷–2⁹ samples: 128–512 blocks, 3–6 %) and the bias of blocks a few τ_int long
        // (−(2τ_int/b) at most: under 15 % for b ≥ 2⁸). 30 % covers both at four spreads.
        CHECK(b.standard_error == Approx(exact).epsilon(0.3));
        const double z = b.mean / b.standard_error; // the true mean is 0
        sum_z2 += z * z;
    }
    // Calibration over the replicas: E[z²] = 1 if the error bars are right; the mean of 40 z² has
    // a spread of √(2/40) ≈ 0.22 (χ²₄₀/40), so [0.5, 1.6] is about ±2.5 spreads.
    const double mean_z2 = sum_z2 / replicas;
    INFO("mean z² over " << replicas << " replicas: " << mean_z2);
    CHECK(mean_z2 > 0.5);
    CHECK(mean_z2 < 1.6);
}

TEST_CASE("blocking: a series too short for its correlation says so", "[core][statistics]") {
    // 256 samples of τ_int ≈ 1000: no level is uncorrelated with sixteen blocks left.
    const std::vector<double> x = ar1(256, 0.999, 7);
    const BlockedMean b = blocked_mean(x);
    CHECK_FALSE(b.converged);
    const BlockedMean tiny = blocked_mean(std::vector<double>{1.0, 2.0, 3.0});
    CHECK_FALSE(tiny.converged);
    CHECK(tiny.mean == 2.0);
    CHECK(tiny.standard_error == Approx(1.0 / std::sqrt(3.0)));
    // The last 2^d samples only: 1000 samples use 512.
    CHECK(blocked_mean(std::vector<double>(1000, 1.5)).samples == 512);
    CHECK(blocked_mean(std::vector<double>(1000, 1.5)).standard_error == 0.0);
}

TEST_CASE("MSER-5: the steady state starts after the transient", "[core][statistics]") {
    // x_k = 5 e^{−k/200} + noise of 0.1: the transient falls below the noise's standard error
    // of a batch mean (0.045) near k = 200 ln(5/0.045) ≈ 940.
    NormalDeviates normal(11);
    std::vector<double> x(20000);
    for (std::size_t k = 0; k < x.size(); ++k) {
        x[k] = 0.8 + 5.0 * std::exp(-static_cast<double>(k) / 200.0) + 0.1 * normal();
    }
    const SteadyState s = mser5(x);
    CHECK(s.found);
    CHECK(s.start % 5 == 0);
    CHECK(s.start > 500);
    CHECK(s.start < 2000);
    // A steady series is kept whole, or nearly.
    std::vector<double> flat(20000);
    for (double& v : flat) {
        v = 0.8 + 0.1 * normal();
    }
    CHECK(mser5(flat).found);
    CHECK(mser5(flat).start < 2000);
    // A drift that never ends: the minimum sits at the end of the half searched.
    std::vector<double> ramp(20000);
    for (std::size_t k = 0; k < ramp.size(); ++k) {
        ramp[k] = 1e-3 * static_cast<double>(k) + 0.1 * normal();
    }
    CHECK_FALSE(mser5(ramp).found);
    CHECK_FALSE(mser5(std::vector<double>(20, 1.0)).found);
}

TEST_CASE("steady state: MSER-5 with Geweke's drift check", "[core][statistics]") {
    NormalDeviates normal(17);
    // The transient of the MSER-5 case: cut, and the rest passes Geweke's diagnostic.
    std::vector<double> transient(20000), flat(20000), growth(400), constant(400, 0.375 * M_PI);
    for (std::size_t k = 0; k < transient.size(); ++k) {
        transient[k] = 0.8 + 5.0 * std::exp(-static_cast<double>(k) / 200.0) + 0.1 * normal();
        flat[k] = 0.8 + 0.1 * normal();
    }
    CHECK(steady_state(transient).found);
    CHECK(steady_state(flat).found);
    CHECK(std::abs(geweke_z(flat)) < 3.0);
    // A series growing as t² to the end: MSER-5's smallest value is at no truncation at all, but
    // the drift check refuses it.
    for (std::size_t k = 0; k < growth.size(); ++k) {
        const double t = 0.01 * static_cast<double>(k);
        growth[k] = 1.0 + t * t;
    }
    CHECK(mser5(growth).found);
    CHECK_FALSE(steady_state(growth).found);
    // A constant up to round-off is steady from its start.
    constant[100] = std::nextafter(constant[100], 2.0);
    CHECK(geweke_z(constant) == 0.0);
    CHECK(steady_state(constant).found);
    CHECK(steady_state(constant).start == 0);
}
