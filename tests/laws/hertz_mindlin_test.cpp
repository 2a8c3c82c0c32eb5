#include "laws/hertz_mindlin.hpp"

#include <catch2/catch.hpp>

#include <cmath>

using namespace grains;

TEST_CASE("Hertz–Mindlin pair stiffness equals the seed's diameter form for equal grains",
          "[laws][hertz]") {
    const hertz_mindlin::Material glass{70e9, 0.3, false};
    const double d = 1e-3, h = 2e-7;
    const hertz_mindlin::PairStiffness k = hertz_mindlin::pair_stiffness(glass, glass, d / 4);
    // F_N = E d^{1/2} h^{3/2} / (3(1 − ν²)); dF_T/dδ = E d^{1/2} h^{1/2} / ((2 − ν)(1 + ν)).
    const double E = 70e9, nu = 0.3;
    CHECK(hertz_mindlin::normal_force(k, h) ==
          Approx(E * std::sqrt(d) * std::pow(h, 1.5) / (3 * (1 - nu * nu))).epsilon(1e-14));
    CHECK(hertz_mindlin::tangential_stiffness(k, h) ==
          Approx(E * std::sqrt(d) * std::sqrt(h) / ((2 - nu) * (1 + nu))).epsilon(1e-14));
    // Elastic energy is the integral of the force: d/dh (2/5 k h^{5/2}) = k h^{3/2}.
    const double dh = 1e-12;
    CHECK((hertz_mindlin::normal_energy(k, h + dh) - hertz_mindlin::normal_energy(k, h - dh)) /
              (2 * dh) ==
          Approx(hertz_mindlin::normal_force(k, h)).epsilon(1e-6));
}

TEST_CASE("a rigid wall contributes no compliance", "[laws][hertz]") {
    const hertz_mindlin::Material steel{208e9, 0.3, false};
    const hertz_mindlin::Material rigid{0.0, 0.3, true};
    CHECK(hertz_mindlin::effective_modulus(steel, rigid) == Approx(208e9 / (1 - 0.09)));
    // G* of a sphere on a rigid plane: G / (2 − ν).
    CHECK(hertz_mindlin::effective_shear_modulus(steel, rigid) == Approx(208e9 / (2 * 1.3) / 1.7));
    // Two different materials: 1/E* adds the compliances.
    const hertz_mindlin::Material nylon{2.5e9, 0.4, false};
    CHECK(1 / hertz_mindlin::effective_modulus(steel, nylon) ==
          Approx((1 - 0.09) / 208e9 + (1 - 0.16) / 2.5e9));
}
