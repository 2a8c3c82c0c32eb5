// Lees–Edwards wrap (core/lees_edwards.hpp): a grain crossing the y faces is shifted by ∓Δ along
// x and its velocity jumps by ∓u, and a million crossings from random positions, faces and
// rounding cases included, never leave a grain outside the box.
#include "core/lees_edwards.hpp"

#include <catch2/catch.hpp>

#include <cmath>
#include <random>
#include <stdexcept>

using namespace grains;

namespace {

template <int D>
Box<D> sheared_box(const Vec<D>& lower, const Vec<D>& upper, bool periodic_2) {
    Box<D> box;
    box.defined = true;
    box.lower = lower;
    box.upper = upper;
    box.periodic.fill(true);
    if constexpr (D == 3) {
        box.periodic[2] = periodic_2;
    }
    return box;
}

double draw(std::mt19937_64& rng, double a, double b) {
    return std::uniform_real_distribution<double>(a, b)(rng);
}

} // namespace

TEST_CASE("Lees-Edwards wrap shifts a crossing grain by the offset and its velocity by the jump",
          "[core][lees_edwards]") {
    const Box<2> box = sheared_box<2>(Vec<2>(-2.0, 1.0), Vec<2>(8.0, 6.0), false);
    const double delta = 3.25;
    const double jump = 0.75; // γ̇ L_1 with γ̇ = 0.15, L_1 = 5
    ImageCount<2> n = ImageCount<2>::Zero();

    // Upward through the top face: re-enters at the bottom, x − Δ, v_0 − u.
    Vec<2> x(4.0, 6.125);
    Vec<2> v(0.5, 2.0);
    wrap_lees_edwards(box, x, v, n, delta, jump);
    CHECK(x[0] == Approx(4.0 - delta).margin(1e-14));
    CHECK(x[1] == Approx(1.125).margin(1e-14));
    CHECK(v[0] == Approx(0.5 - jump).margin(1e-15));
    CHECK(v[1] == 2.0);
    CHECK(n == ImageCount<2>(0, 1));

    // The same, shifted out through the lower x face: wrapped by +L_0, n_0 = −1.
    x = Vec<2>(1.0, 6.125);
    n.setZero();
    wrap_lees_edwards(box, x, v, n, delta, jump);
    CHECK(x[0] == Approx(1.0 - delta + 10.0).margin(1e-14));
    CHECK(n == ImageCount<2>(-1, 1));

    // Downward: x + Δ, v_0 + u, then x wrapped along axis 0 (7 + 3.25 − 10), n_0 counts it.
    x = Vec<2>(7.0, 0.5);
    v = Vec<2>(0.5, -2.0);
    n.setZero();
    wrap_lees_edwards(box, x, v, n, delta, jump);
    CHECK(x[0] == Approx(7.0 + delta - 10.0).margin(1e-14));
    CHECK(x[1] == Approx(5.5).margin(1e-14));
    CHECK(v[0] == Approx(0.5 + jump).margin(1e-15));
    CHECK(n == ImageCount<2>(1, -1));

    // Three periods up at once: three shifts and three jumps.
    x = Vec<2>(0.0, 1.0 + 3.0 * 5.0 + 0.5);
    v = Vec<2>(0.0, 0.0);
    n.setZero();
    wrap_lees_edwards(box, x, v, n, delta, jump);
    CHECK(x[0] == Approx(0.0 - 3.0 * delta + 10.0).margin(1e-13));
    CHECK(x[1] == Approx(1.5).margin(1e-14));
    CHECK(v[0] == Approx(-3.0 * jump).margin(1e-15));
    CHECK(n == ImageCount<2>(-1, 3));

    // Inside the box: nothing changes.
    x = Vec<2>(3.0, 3.0);
    v = Vec<2>(1.0, 1.0);
    n.setZero();
    wrap_lees_edwards(box, x, v, n, delta, jump);
    CHECK(x == Vec<2>(3.0, 3.0));
    CHECK(v == Vec<2>(1.0, 1.0));
    CHECK(n == ImageCount<2>(0, 0));

    // A non-finite coordinate is left alone; the box must be periodic on axes 0 and 1.
    x = Vec<2>(3.0, std::nan(""));
    wrap_lees_edwards(box, x, v, n, delta, jump);
    CHECK(x[0] == 3.0);
    CHECK(v[0] == 1.0);
    Box<2> walled = box;
    walled.periodic[1] = false;
    CHECK_THROWS_AS(wrap_lees_edwards(walled, x, v, n, delta, jump), std::invalid_argument);
    x = Vec<2>(0.0, 1e300);
    CHECK_THROWS_AS(wrap_lees_edwards(box, x, v, n, delta, jump), RunFailure);
}

TEST_CASE("Lees-Edwards wrap keeps the sheared image of a crossing grain in place",
          "[core][lees_edwards]") {
    // x_new + n_0 L_0 + n_1 Δ e_0 + n_1 L_1 e_1 = x_old and v_new + n_1 u = v_old at fixed Δ:
    // the image the neighbour search would list for the wrapped grain is the unwrapped point.
    std::mt19937_64 rng(4);
    const Box<3> box = sheared_box<3>(Vec<3>(-1.0, -2.0, 0.0), Vec<3>(3.0, 5.0, 2.0), true);
    const Vec<3> L = box.length();
    for (int k = 0; k < 10000; ++k) {
        const double delta = draw(rng, -0.5 * L[0], 0.5 * L[0]);
        const double jump = draw(rng, -3.0, 3.0);
        Vec<3> x(draw(rng, -10.0, 10.0), draw(rng, -20.0, 20.0), draw(rng, -5.0, 5.0));
        Vec<3> v(draw(rng, -1.0, 1.0), draw(rng, -1.0, 1.0), draw(rng, -1.0, 1.0));
        const Vec<3> x_old = x;
        const Vec<3> v_old = v;
        ImageCount<3> n = ImageCount<3>::Zero();
        wrap_lees_edwards(box, x, v, n, delta, jump);
        INFO("x = " << x_old.transpose() << ", delta = " << delta);
        CHECK(x[0] + n[0] * L[0] + n[1] * delta == Approx(x_old[0]).margin(1e-12));
        CHECK(x[1] + n[1] * L[1] == Approx(x_old[1]).margin(1e-12));
        CHECK(x[2] + n[2] * L[2] == Approx(x_old[2]).margin(1e-12));
        CHECK(v[0] + n[1] * jump == Approx(v_old[0]).margin(1e-12));
        CHECK(v[1] == v_old[1]);
        CHECK(v[2] == v_old[2]);
    }
}

TEST_CASE("Lees-Edwards wrap never loses a grain in a million crossings", "[core][lees_edwards]") {
    std::mt19937_64 rng(20261219);
    // Boxes away from the origin and not, so that x − k Δ and x − k L round.
    const Box<2> boxes[] = {
        sheared_box<2>(Vec<2>(0.0, 0.0), Vec<2>(1.0, 1.0), false),
        sheared_box<2>(Vec<2>(-3.7, 1e3), Vec<2>(0.1, 1e3 + 0.3), false),
        sheared_box<2>(Vec<2>(1e6, -1e-3), Vec<2>(1e6 + 7.0, 2e-3), false),
    };
    std::size_t lost = 0;
    std::size_t crossings = 0;
    std::size_t faces = 0;
    for (int k = 0; k < 1000000; ++k) {
        const Box<2>& box = boxes[k % 3];
        const Vec<2> L = box.length();
        const double half = 0.5 * L[0];
        const int pick = std::uniform_int_distribution<int>(0, 5)(rng);
        const double delta = pick == 0   ? -half
                             : pick == 1 ? std::nextafter(half, 0.0)
                             : pick == 2 ? half
                                         : draw(rng, -half, half);
        Vec<2> x;
        for (int a = 0; a < 2; ++a) {
            const int where = std::uniform_int_distribution<int>(0, 7)(rng);
            const double lo = box.lower[a];
            const double hi = box.upper[a];
            x[a] = where == 0   ? hi                           // exactly on the upper face
                   : where == 1 ? lo                           // exactly on the lower face
                   : where == 2 ? std::nextafter(lo, lo - 1.0) // a hair below the lower face
                   : where == 3 ? std::nextafter(hi, hi + 1.0) // a hair above the upper face
                   : where == 4 ? lo - draw(rng, 0.0, 1e-15) * L[a]
                   : where == 5 ? draw(rng, lo - 3.0 * L[a], hi + 3.0 * L[a])
                                : draw(rng, lo - 0.1 * L[a], hi + 0.1 * L[a]);
            faces += where < 5 ? 1 : 0;
        }
        Vec<2> v(draw(rng, -1.0, 1.0), 0.0);
        ImageCount<2> n = ImageCount<2>::Zero();
        wrap_lees_edwards(box, x, v, n, delta, /*velocity_jump=*/0.5 * L[1]);
        crossings += n[1] != 0 ? 1 : 0;
        bool inside = std::isfinite(v[0]);
        for (int a = 0; a < 2; ++a) {
            inside = inside && std::isfinite(x[a]) && x[a] >= box.lower[a] && x[a] < box.upper[a];
        }
        lost += inside ? 0 : 1;
    }
    CHECK(lost == 0);
    CHECK(crossings > 400000);
    CHECK(faces > 1000000);
}

TEST_CASE("shear offset wrapped to -L/2 <= offset < L/2", "[core][lees_edwards]") {
    CHECK(wrap_shear_offset(0.0, 4.0) == 0.0);
    CHECK(wrap_shear_offset(-2.0, 4.0) == -2.0);
    CHECK(wrap_shear_offset(2.0, 4.0) == -2.0);
    CHECK(wrap_shear_offset(5.0, 4.0) == 1.0);
    CHECK(wrap_shear_offset(-6.5, 4.0) == 1.5);
    std::mt19937_64 rng(9);
    for (int k = 0; k < 100000; ++k) {
        const double L = std::pow(10.0, draw(rng, -3.0, 3.0));
        const double offset = k % 4 == 0 ? std::nextafter(0.5 * L * (k % 8 == 0 ? 1 : -1), 0.0) +
                                               std::floor(draw(rng, -1e6, 1e6)) * L
                                         : draw(rng, -1e3, 1e3) * L;
        const double w = wrap_shear_offset(offset, L);
        INFO("offset " << offset << ", L " << L);
        CHECK(w >= -0.5 * L);
        CHECK(w < 0.5 * L);
    }
}
