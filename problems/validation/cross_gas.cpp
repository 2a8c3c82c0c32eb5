// Cross-method case 2 (validation/cross/README.md): homogeneous cooling of a dilute inelastic
// gas, ed against stiff md on the same initial states.
//
// Gases of problems/gas/granular_gas.hpp (equal disks d = 1, ρ = 1, T_0 = 1, periodic box,
// φ = 0.1), e_N = 0.8, μ = 0; md with the linear law at k_n = 1e5 (overlaps δ/d ≈ 5e-3 at the
// mean approach speed, so that binary collisions dominate). Both methods return e_N exactly for
// an isolated collision, so their T(t) = Σ m v²/(D n) must agree while the gas stays dilute and
// homogeneous. T is measured at the output instants and averaged over the seeds; Haff's law
// T = T_0/(1 + t/t_0)² makes T^(−1/2) a line of slope 1/(t_0 √T_0), fitted through every instant
// for each method, and md's t_0 is checked against ed's: the fit averages the fluctuations that
// a comparison instant by instant would see (the largest |T_md/T_ed − 1| is reported). The
// Enskog t_0 of validation/ed/README.md §3 is reported beside them (ed's own case asserts it).
//
// Quick: 2 × 400 disks, t_end = t_0/2; full: 4 × 1000 disks, t_end = t_0.
#include "problems/cli/report_text.hpp"
#include "problems/gas/granular_gas.hpp"
#include "problems/validation/cross_cases.hpp"

#include <cmath>
#include <numbers>

namespace grains {

namespace {

std::string g(double x) {
    return report_text::number(x);
}

// t_0 = 2 D/((1 − e²) ω), ω = 2 n σ χ √(π T/m) (2D, Henderson's χ = (1 − 7φ/16)/(1 − φ)²).
double haff_time(double phi, double e, double mass) {
    const double density = phi / (std::numbers::pi / 4.0);
    const double chi = (1.0 - 7.0 * phi / 16.0) / ((1.0 - phi) * (1.0 - phi));
    const double omega = 2.0 * density * chi * std::sqrt(std::numbers::pi / mass);
    return 2.0 * 2.0 / ((1.0 - e * e) * omega);
}

} // namespace

ValidationOutcome cross_cooling_gas(const ValidationContext& context) {
    ValidationOutcome out;
    const bool full = context.size == ValidationSize::full;
    const double phi = 0.1, e = 0.8;
    const std::size_t n = full ? 1000 : 400;
    const int seeds = full ? 4 : 2;
    const double mass = std::numbers::pi / 4.0;
    const double t0 = haff_time(phi, e, mass);
    const double t_end = full ? t0 : 0.5 * t0;
    // Three standard deviations of the fitted t_0 between independent gases, σ ≈ 0.6/√(seeds n)
    // (measured: 6 % with 1 × 200 disks, 1 % with 4 × 1000; README §2).
    const double tolerance = 3.0 * 0.6 / std::sqrt(static_cast<double>(seeds * n));

    std::vector<double> time, t_ed, t_md;
    for (int s = 0; s < seeds; ++s) {
        GasSpec spec;
        spec.grains = n;
        spec.solid_fraction = phi;
        spec.seed = static_cast<std::uint64_t>(s + 1);
        Scene<2> scene = granular_gas<2>(spec);
        scene.law.restitution = e;
        scene.law.kn = 1e5;
        scene.duration = t_end;
        scene.output_interval = t_end / 20.0;
        for (const char* method : {"ed", "md"}) {
            const cross_case::MethodRun<2> r =
                cross_case::run<2>(scene, method, context, "cooling_gas_" + std::to_string(s));
            const std::vector<double> t = cross_case::series(r.file, "time");
            const std::vector<double> energy = cross_case::series(r.file, "kinetic_energy");
            std::vector<double>& target = std::string(method) == "ed" ? t_ed : t_md;
            target.resize(energy.size(), 0.0);
            for (std::size_t k = 0; k < energy.size(); ++k) {
                target[k] += 2.0 * energy[k] / (2.0 * static_cast<double>(n) * seeds);
            }
            if (time.empty()) {
                time = t;
            }
        }
    }
    double worst = 0.0, worst_time = 0.0;
    const std::size_t rows = std::min(t_ed.size(), t_md.size());
    std::vector<double> t, root_ed, root_md;
    for (std::size_t k = 0; k < rows; ++k) {
        const double d = std::abs(t_md[k] / t_ed[k] - 1.0);
        if (d > worst) {
            worst = d;
            worst_time = time[k];
        }
        t.push_back(time[k]);
        root_ed.push_back(1.0 / std::sqrt(t_ed[k]));
        root_md.push_back(1.0 / std::sqrt(t_md[k]));
    }
    // Haff: T^(−1/2) = (1 + t/t_0)/√T_0, a line of slope 1/t_0; the fit uses every instant.
    const double t0_ed = 1.0 / cross_case::slope(t, root_ed, 0.0, t_end);
    const double t0_md = 1.0 / cross_case::slope(t, root_md, 0.0, t_end);
    out.relative("cooling time t_0 of md, from a line through T^(−1/2) (" + std::to_string(seeds) +
                     " × " + std::to_string(n) + " disks, t ≤ " + g(t_end) + ")",
                 t0_md, t0_ed, tolerance,
                 "ed's t_0 from the same fit (tolerance: README §2, from the spread between "
                 "seeds)");
    out.notes.push_back("Enskog t_0 = " + g(t0) + "; fitted t_0: ed " + g(t0_ed) + ", md " +
                        g(t0_md) + "; T(t_end) = " + g(t_ed[rows - 1]) + " (ed), " +
                        g(t_md[rows - 1]) + " (md); largest |T_md/T_ed − 1| over the instants " +
                        g(worst) + " at t = " + g(worst_time));
    return out;
}

} // namespace grains
