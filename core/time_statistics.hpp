#pragma once
// Statistics of a time series sampled at equal intervals (docs/theory/statistics.md): the mean
// with its standard error for correlated samples, by blocking, and the start of the steady state,
// by MSER-5.
//
// Blocking (Flyvbjerg and Petersen 1989): averaging neighbours in pairs, level after level,
// leaves the mean unchanged and makes the block means less and less correlated; once they are
// uncorrelated, s²/(n − 1) of the block means is the variance of the mean. The level is chosen by
// Jonsson's test (2018): the first level from which on the lag-one autocovariances of the block
// means are compatible with zero, at 99 % (a χ² test on the statistics M_j).
//
// MSER-5 (White 1997; White, Cobb and Spratt 2000): the series is cut into batches of 5 samples;
// the truncation d (in batches, over the first half) minimises the squared standard error of the
// mean of the batches kept, Σ_{i ≥ d} (b_i − b̄_d)² / (m − d)²; the steady state starts at 5 d.
// What is kept is then checked for a drift by Geweke's diagnostic (steady_state).
#include <cstddef>
#include <span>
#include <vector>

namespace grains {

struct BlockedMean {
    double mean = 0.0;
    double standard_error = 0.0;   // of the mean
    std::size_t samples = 0;       // used (the last 2^d of the series)
    std::size_t level = 0;         // blocking level chosen: blocks of 2^level samples
    bool converged = false;        // a level passed the test with at least 4 blocks left
    double correlation_time = 0.0; // τ_int = N se² / (2 s²), in samples: ½ if uncorrelated
};

// Mean and standard error of x by blocking. The series is used from its end, on the largest
// power-of-two number of samples it has (the start of a series is the part least likely to be
// in the steady state). Fewer than 16 samples: the plain standard error, converged = false.
// When no level passes, the error of the last level with 16 blocks is given, converged = false
// (it is then a lower bound: the series is too short for its correlation time).
BlockedMean blocked_mean(std::span<const double> x);

struct SteadyState {
    std::size_t start = 0; // first sample of the steady state
    bool found = false;    // false when the minimum falls at the end of the half searched:
                           // the series has not settled (or is too short: fewer than 50 samples)
};

// MSER-5 truncation point of x.
SteadyState mser5(std::span<const double> x);

// Geweke's diagnostic (1992) on x: z = (x̄_A − x̄_B)/√(se_A² + se_B²) between its first 10 % and
// its last 50 %, the standard errors by blocking; 0 when the two means agree to round-off
// (10⁻¹² of their size).
double geweke_z(std::span<const double> x);

// Where x is steady: the MSER-5 start, found only if the part kept also passes Geweke's
// diagnostic (|z| ≤ 3). MSER-5 alone cuts transients that decay; a series that keeps drifting
// (growing as t², say) can have its smallest MSER at no truncation at all.
SteadyState steady_state(std::span<const double> x);

// A series as a run file holds it, with the instants where it has no value (NaN: a measurement
// without contacts or grains in its region) left out, with their times.
struct TimedSeries {
    std::vector<double> time;
    std::vector<double> x;
};

TimedSeries finite_samples(std::span<const double> time, std::span<const double> x);

// The blocked mean of the samples at t ≥ from (the first sample at or after it); used_from is
// the time of the first sample the mean uses (blocking keeps the last 2^k samples).
struct SeriesMean {
    double start_time = 0.0; // of the first sample at or after `from`
    double used_from = 0.0;
    BlockedMean mean;
};

SeriesMean mean_from(const TimedSeries& series, double from);

// The time where the steady state of the series starts (steady_state), and whether it was
// found; an empty series starts at 0, not found.
struct SteadyStart {
    double time = 0.0;
    bool found = false;
};

SteadyStart steady_start(const TimedSeries& series);

} // namespace grains
