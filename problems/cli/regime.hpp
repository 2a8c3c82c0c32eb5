#pragma once
// The regime advisor: where a scene stands in the seed's table of regimes (the seed's
// conclusion, Table "tab:param"; PHYSICS.md §5.3), from the dimensionless numbers of PHYSICS.md
// §3 (the seed's §2.3.4) that its imposed pressure, shear rate, stiffness, restitution,
// friction and cohesion define; which parameters the seed found to matter there, and which
// methods suit it and why (the seed's §2.2.1–§2.2.3). docs/theory/regimes.md gives every
// formula, threshold and source.
//
// classify_regime is pure (numbers in, table out); regime_inputs reads the numbers from a scene.
#include "core/scene.hpp"

#include <cmath>
#include <limits>
#include <ostream>
#include <string>
#include <vector>

namespace grains {

enum class StiffnessLaw { none, linear, hertz };

struct RegimeInputs {
    static constexpr double unknown = std::numeric_limits<double>::quiet_NaN();
    int dimension = 2;
    double mean_mass = unknown;     // m, over the free grains
    double mean_diameter = unknown; // d
    double pressure = unknown;      // P imposed (NaN: none)
    std::string pressure_source;    // where P comes from, or why there is none
    double shear_rate = unknown;    // γ̇, or a strain rate ε̇ (NaN: none)
    std::string shear_source;       // likewise
    StiffnessLaw law = StiffnessLaw::none;
    double kn = 0.0;             // K_N, linear law
    double youngs_modulus = 0.0; // E, Hertz law
    double restitution = 1.0;    // e_N
    double friction = 0.0;       // μ
    double cohesion = 0.0;       // γ of the 2D model F = −γ √(d h) (md)
    double cohesion_force = 0.0; // F_0 of rigid grains (cd)
};

// A number of PHYSICS.md §3: its value (NaN when the scene does not define it), the formula it
// was computed with, and what it was computed from or why it was not.
struct RegimeNumber {
    std::string name;
    double value = RegimeInputs::unknown;
    std::string formula;
    std::string note;
    bool known() const { return std::isfinite(value); }
};

// The rows of the seed's table (its conclusion): I < 10⁻³ the quasi-static rows (small strains,
// critical state), 10⁻³ ≤ I ≤ 0.1 dense flows, I > 0.1 the collisional regime.
enum class FlowRegime { unknown, quasi_static, dense, collisional };
// The names of the seed's plane-shear study (§4.2.1): I < 0.01 quasi-static, 0.01 ≤ I ≤ 0.2
// intermediate, I > 0.2 collisional.
enum class ShearRegime { unknown, quasi_static, intermediate, collisional };

struct RegimeFactor {
    std::string parameter; // "preparation", "I", "κ", "e_N or ζ", "μ", "η"
    std::string matters;   // "yes", "no", "yes?"…: the table's entry, adapted as `why` says
    std::string why;       // with its source
};

struct MethodAdvice {
    std::string method;  // md, cd, ed
    std::string verdict; // "suited", "possible", "not suited", "cannot run", "depends on I"
    std::string why;     // with its source
};

struct Regime {
    RegimeNumber inertial_number;       // I
    RegimeNumber stiffness_number;      // κ
    RegimeNumber cohesion_number;       // η = γ²/(K_N P) (2D model), γ²/(K_N P d) in 3D
    RegimeNumber cohesion_force_number; // F_0/(P d^(D−1))
    double restitution = 1.0;
    double friction = 0.0;
    FlowRegime flow = FlowRegime::unknown;
    ShearRegime shear = ShearRegime::unknown;
    int rigid = -1; // 1: κ > 10³ (or no stiffness: rigid grains), 0: κ ≤ 10³, −1: unknown
    std::string flow_text, shear_text, rigidity_text;
    std::vector<RegimeFactor> factors;
    std::vector<MethodAdvice> methods;
};

// Thresholds (docs/theory/regimes.md).
inline constexpr double quasi_static_inertial_number = 1e-3;       // the seed's table
inline constexpr double collisional_inertial_number = 0.1;         // the seed's table
inline constexpr double shear_quasi_static_inertial_number = 0.01; // seed §4.2.1
inline constexpr double shear_collisional_inertial_number = 0.2;   // seed §4.2.1
inline constexpr double rigid_stiffness_number = 1e3;              // seed's table, PHYSICS.md §5.3
inline constexpr double steady_cohesion_number = 12.0; // seed §4.2.2: steady flows for η < 12

Regime classify_regime(const RegimeInputs& in);

FlowRegime flow_regime(double inertial_number);
ShearRegime shear_regime(double inertial_number);

// The inputs a scene defines (docs/theory/regimes.md, "From a scene").
template <int D>
RegimeInputs regime_inputs(const Scene<D>& scene);

// The advisor's table as `grains check` prints it.
void print_regime(const Regime& regime, std::ostream& out);

extern template RegimeInputs regime_inputs<2>(const Scene<2>&);
extern template RegimeInputs regime_inputs<3>(const Scene<3>&);

} // namespace grains
