#include "core/time_statistics.hpp"

#include <algorithm>
#include <cmath>
#include <vector>

namespace grains {

namespace {

// The 0.99 quantile of χ² with ν degrees of freedom, by the Wilson–Hilferty cube (within 1 % of
// the tabulated values from ν = 1 on: 6.60 against 6.63 at ν = 1, 23.21 against 23.21 at 10).
double chi2_quantile_99(double nu) {
    constexpr double z = 2.3263478740408408; // the standard normal's 0.99 quantile
    const double a = 2.0 / (9.0 * nu);
    const double c = 1.0 - a + z * std::sqrt(a);
    return nu * c * c * c;
}

BlockedMean plain(std::span<const double> x) {
    BlockedMean r;
    r.samples = x.size();
    if (x.empty()) {
        return r;
    }
    double sum = 0.0;
    for (double v : x) {
        sum += v;
    }
    r.mean = sum / static_cast<double>(x.size());
    if (x.size() > 1) {
        double ss = 0.0;
        for (double v : x) {
            ss += (v - r.mean) * (v - r.mean);
        }
        const double n = static_cast<double>(x.size());
        r.standard_error = std::sqrt(ss / (n - 1.0) / n);
    }
    return r;
}

} // namespace

BlockedMean blocked_mean(std::span<const double> x) {
    if (x.size() < 4) {
        return plain(x);
    }
    std::size_t d = 0;
    while ((std::size_t{2} << d) <= x.size()) {
        ++d;
    }
    const std::size_t total = std::size_t{1} << d;
    std::vector<double> b(x.end() - static_cast<std::ptrdiff_t>(total), x.end());
    BlockedMean r = plain(b);
    const double mean = r.mean;

    // Per level k (blocks of 2^k samples): n_k blocks, their variance σ²_k (1/n_k convention) and
    // lag-one autocovariance γ_k about the mean.
    std::vector<double> n(d), sigma2(d), gamma(d);
    for (std::size_t k = 0; k < d; ++k) {
        const std::size_t m = b.size();
        double s = 0.0, g = 0.0;
        for (std::size_t i = 0; i < m; ++i) {
            const double u = b[i] - mean;
            s += u * u;
            if (i + 1 < m) {
                g += u * (b[i + 1] - mean);
            }
        }
        n[k] = static_cast<double>(m);
        sigma2[k] = s / n[k];
        gamma[k] = g / n[k];
        for (std::size_t i = 0; i < m / 2; ++i) {
            b[i] = 0.5 * (b[2 * i] + b[2 * i + 1]);
        }
        b.resize(m / 2);
    }
    if (!(sigma2[0] > 0.0)) { // a constant series: its mean is exact
        r.converged = true;
        r.standard_error = 0.0;
        return r;
    }
    // Jonsson (2018), eq. (13)–(15): M_j = n_j ((n_j − 1) σ²_j / n_j² + γ_j)² / σ⁴_j; the level is
    // the first k with Σ_{j ≥ k} M_j below the χ²_{d−k} 0.99 quantile.
    std::vector<double> tail(d + 1, 0.0);
    for (std::size_t j = d; j-- > 0;) {
        double m = 0.0;
        if (sigma2[j] > 0.0) {
            const double q = (n[j] - 1.0) * sigma2[j] / (n[j] * n[j]) + gamma[j];
            m = n[j] * q * q / (sigma2[j] * sigma2[j]);
        }
        tail[j] = tail[j + 1] + m;
    }
    // At least 16 blocks: with fewer the test has no power (a series far shorter than its
    // correlation time passes it at 4 blocks) and the error of the error exceeds 18 %.
    if (d < 4) {
        r.standard_error = std::sqrt(sigma2[0] / (n[0] - 1.0));
        return r;
    }
    std::size_t level = d - 4;
    r.converged = false;
    for (std::size_t k = 0; k + 4 <= d; ++k) {
        if (tail[k] < chi2_quantile_99(static_cast<double>(d - k))) {
            level = k;
            r.converged = true;
            break;
        }
    }
    r.level = level;
    r.standard_error = std::sqrt(sigma2[level] / (n[level] - 1.0));
    // τ_int = N se² / (2 s²), s² the samples' unbiased variance: ½ for uncorrelated samples.
    const double s2 = sigma2[0] * n[0] / (n[0] - 1.0);
    r.correlation_time = 0.5 * n[0] * r.standard_error * r.standard_error / s2;
    return r;
}

SteadyState mser5(std::span<const double> x) {
    SteadyState r;
    constexpr std::size_t batch = 5;
    const std::size_t m = x.size() / batch;
    if (m < 2) {
        return r;
    }
    std::vector<double> b(m);
    double grand = 0.0;
    for (std::size_t i = 0; i < m; ++i) {
        double s = 0.0;
        for (std::size_t k = 0; k < batch; ++k) {
            s += x[i * batch + k];
        }
        b[i] = s / batch;
        grand += b[i];
    }
    grand /= static_cast<double>(m);
    // Suffix sums of the batch means about their grand mean (no cancellation of a large mean).
    std::vector<double> s1(m + 1, 0.0), s2(m + 1, 0.0);
    for (std::size_t i = m; i-- > 0;) {
        const double u = b[i] - grand;
        s1[i] = s1[i + 1] + u;
        s2[i] = s2[i + 1] + u * u;
    }
    const std::size_t last = m / 2; // truncations searched: 0 … m/2
    double best = INFINITY;
    std::size_t best_d = 0;
    for (std::size_t d = 0; d <= last; ++d) {
        const double k = static_cast<double>(m - d);
        const double ss = std::max(0.0, s2[d] - s1[d] * s1[d] / k);
        const double value = ss / (k * k);
        if (value < best) {
            best = value;
            best_d = d;
        }
    }
    r.start = best_d * batch;
    r.found = best_d < last && m >= 2 * batch;
    return r;
}

double geweke_z(std::span<const double> x) {
    const std::size_t n = x.size();
    const std::size_t a = n / 10;
    if (a < 2) {
        return 0.0;
    }
    const BlockedMean first = blocked_mean(x.subspan(0, a));
    const BlockedMean last = blocked_mean(x.subspan(n - n / 2));
    const double difference = first.mean - last.mean;
    const double scale = std::max(std::abs(first.mean), std::abs(last.mean));
    if (std::abs(difference) <= 1e-12 * scale) {
        return 0.0;
    }
    const double error = std::sqrt(first.standard_error * first.standard_error +
                                   last.standard_error * last.standard_error);
    return error > 0.0 ? difference / error : INFINITY;
}

SteadyState steady_state(std::span<const double> x) {
    SteadyState s = mser5(x);
    if (s.found && std::abs(geweke_z(x.subspan(s.start))) > 3.0) {
        s.found = false;
    }
    return s;
}

TimedSeries finite_samples(std::span<const double> time, std::span<const double> x) {
    TimedSeries s;
    for (std::size_t k = 0; k < x.size() && k < time.size(); ++k) {
        if (std::isfinite(x[k])) {
            s.time.push_back(time[k]);
            s.x.push_back(x[k]);
        }
    }
    return s;
}

SeriesMean mean_from(const TimedSeries& series, double from) {
    SeriesMean m;
    const std::size_t n = series.x.size();
    const auto first = static_cast<std::size_t>(
        std::lower_bound(series.time.begin(), series.time.end(), from) - series.time.begin());
    m.start_time = first < n ? series.time[first] : (n == 0 ? 0.0 : series.time.back());
    m.mean = blocked_mean(std::span<const double>(series.x).subspan(std::min(first, n)));
    const std::size_t used = n - m.mean.samples;
    m.used_from = used < n ? series.time[used] : m.start_time;
    return m;
}

SteadyStart steady_start(const TimedSeries& series) {
    if (series.x.empty()) {
        return {};
    }
    const SteadyState s = steady_state(series.x);
    return {series.time[std::min(s.start, series.x.size() - 1)], s.found};
}

} // namespace grains
