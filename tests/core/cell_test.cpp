// The periodic cell (core/cell.hpp): the Lees–Edwards wrap — a grain crossing the y faces is
// shifted by ∓Δ along x and its velocity jumps by ∓u, and a million crossings from random
// positions, faces and rounding cases included, never leave a grain outside the cell —, the
// velocity change of a crossing in a deforming cell, and the advance of the cell.
#include "core/boundary.hpp"
#include "core/boundary_motion.hpp"
#include "core/errors.hpp"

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

// Cell::wrap with offset Δ, velocity jump u = γ̇ L_1 and w wraps of Δ; the velocity change goes
// into v.
template <int D>
void le_wrap(const Box<D>& box, Vec<D>& x, Vec<D>& v, ImageCount<D>& n, double delta, double jump,
             std::int64_t wraps = 0) {
    Cell<D> cell;
    cell.lower = box.lower;
    cell.upper = box.upper;
    cell.periodic = box.periodic;
    cell.shear_offset = delta;
    cell.shear_rate = jump / (box.upper[1] - box.lower[1]);
    cell.shear_wraps = wraps;
    v += cell.wrap(x, n);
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
    le_wrap(box, x, v, n, delta, jump);
    CHECK(x[0] == Approx(4.0 - delta).margin(1e-14));
    CHECK(x[1] == Approx(1.125).margin(1e-14));
    CHECK(v[0] == Approx(0.5 - jump).margin(1e-15));
    CHECK(v[1] == 2.0);
    CHECK(n == ImageCount<2>(0, 1));

    // The same, shifted out through the lower x face: wrapped by +L_0, n_0 = −1.
    x = Vec<2>(1.0, 6.125);
    n.setZero();
    le_wrap(box, x, v, n, delta, jump);
    CHECK(x[0] == Approx(1.0 - delta + 10.0).margin(1e-14));
    CHECK(n == ImageCount<2>(-1, 1));

    // Downward: x + Δ, v_0 + u, then x wrapped along axis 0 (7 + 3.25 − 10), n_0 counts it.
    x = Vec<2>(7.0, 0.5);
    v = Vec<2>(0.5, -2.0);
    n.setZero();
    le_wrap(box, x, v, n, delta, jump);
    CHECK(x[0] == Approx(7.0 + delta - 10.0).margin(1e-14));
    CHECK(x[1] == Approx(5.5).margin(1e-14));
    CHECK(v[0] == Approx(0.5 + jump).margin(1e-15));
    CHECK(n == ImageCount<2>(1, -1));

    // Three periods up at once: three shifts and three jumps.
    x = Vec<2>(0.0, 1.0 + 3.0 * 5.0 + 0.5);
    v = Vec<2>(0.0, 0.0);
    n.setZero();
    le_wrap(box, x, v, n, delta, jump);
    CHECK(x[0] == Approx(0.0 - 3.0 * delta + 10.0).margin(1e-13));
    CHECK(x[1] == Approx(1.5).margin(1e-14));
    CHECK(v[0] == Approx(-3.0 * jump).margin(1e-15));
    CHECK(n == ImageCount<2>(-1, 3));

    // Inside the box: nothing changes.
    x = Vec<2>(3.0, 3.0);
    v = Vec<2>(1.0, 1.0);
    n.setZero();
    le_wrap(box, x, v, n, delta, jump);
    CHECK(x == Vec<2>(3.0, 3.0));
    CHECK(v == Vec<2>(1.0, 1.0));
    CHECK(n == ImageCount<2>(0, 0));

    // A non-finite coordinate is left alone; a diverged one is a run failure.
    x = Vec<2>(3.0, std::nan(""));
    le_wrap(box, x, v, n, delta, jump);
    CHECK(x[0] == 3.0);
    CHECK(v[0] == 1.0);
    x = Vec<2>(0.0, 1e300);
    CHECK_THROWS_AS(le_wrap(box, x, v, n, delta, jump), RunFailure);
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
        le_wrap(box, x, v, n, delta, jump);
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
        le_wrap(box, x, v, n, delta, /*velocity_jump=*/0.5 * L[1]);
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

TEST_CASE("Lees-Edwards wraps of the offset are counted in the flow-axis image",
          "[core][lees_edwards]") {
    // With Δ_total = Δ + w L_0, a crossing by k counts −k w on the flow axis, so that
    // x_new + n_0 L_0 + n_1 Δ_total = x_old: the unwrapped position takes the whole shear.
    std::mt19937_64 rng(11);
    const Box<2> box = sheared_box<2>(Vec<2>(0.0, 0.0), Vec<2>(6.0, 4.0), false);
    for (int k = 0; k < 10000; ++k) {
        const double delta = draw(rng, -3.0, 3.0);
        const std::int64_t w = std::uniform_int_distribution<std::int64_t>(-50, 50)(rng);
        Vec<2> x(draw(rng, -6.0, 12.0), draw(rng, -8.0, 12.0));
        Vec<2> v(0.0, 0.0);
        const Vec<2> x_old = x;
        ImageCount<2> n = ImageCount<2>::Zero();
        le_wrap(box, x, v, n, delta, 1.0, w);
        const double total = delta + static_cast<double>(w) * 6.0;
        CHECK(x[0] + n[0] * 6.0 + n[1] * total == Approx(x_old[0]).margin(1e-11));
        CHECK(x[1] + n[1] * 4.0 == Approx(x_old[1]).margin(1e-12));
    }
}

TEST_CASE("a grain crossing a face of a deforming cell takes its image's velocity",
          "[core][cell]") {
    Cell<3> cell;
    cell.lower = Vec<3>(0.0, 0.0, 0.0);
    cell.upper = Vec<3>(2.0, 4.0, 5.0);
    cell.periodic = {true, true, true};
    cell.length_rate = Vec<3>(0.2, -0.8, 0.0);
    // The image above along y moves at L̇_1 = −0.8 relative: a grain that leaves through the top
    // re-enters at the bottom 0.8 faster along y.
    Vec<3> x(1.0, 4.5, 2.0);
    ImageCount<3> n = ImageCount<3>::Zero();
    const Vec<3> dv = cell.wrap(x, n);
    CHECK(x == Vec<3>(1.0, 0.5, 2.0));
    CHECK(dv == Vec<3>(0.0, 0.8, 0.0));
    CHECK(n == ImageCount<3>(0, 1, 0));
    // The image velocities and the mean flow agree: u(x + offset(s)) = u(x) + jump(s).
    const ImageCount<3> s(1, -1, 0);
    const Vec<3> p(0.3, 1.7, 4.2);
    CHECK(
        (cell.affine_velocity(p + cell.offset(s)) - cell.affine_velocity(p) - cell.velocity_jump(s))
            .norm() < 1e-15);
}

TEST_CASE("the cell advances at its rates and wraps its Lees-Edwards offset",
          "[core][cell][lees_edwards]") {
    Scene<2> scene;
    scene.box.defined = true;
    scene.box.lower = Vec<2>(0.0, 0.0);
    scene.box.upper = Vec<2>(4.0, 2.0);
    scene.box.periodic = {true, true};
    scene.cell.defined = true;
    scene.cell.strain_rate = Vec<2>(0.0, 0.5);
    scene.cell.shear_rate = 1.0;
    const BoundaryMotion<2> boundary(scene);
    State<2> state = scene.initial;
    boundary.start(state);
    // 1000 steps of 10⁻³: L_1 = 2 (1 + 0.5 t) = 3 at t = 1, about the fixed centre; Δ_total =
    // ∫ γ̇ L_1 = 2 (1 + 0.25) = 2.5, exact for the mean L_1 of each step (L_1 linear in t).
    for (int k = 0; k < 1000; ++k) {
        boundary.advance_cell(state.cell, 1e-3);
    }
    CHECK(state.cell.length()[1] == Approx(3.0).epsilon(1e-12));
    CHECK(state.cell.centre()[1] == Approx(1.0).epsilon(1e-14));
    CHECK(state.cell.length()[0] == 4.0);
    const double total = state.cell.shear_offset + state.cell.shear_wraps * 4.0;
    CHECK(total == Approx(2.5).epsilon(1e-12));
    CHECK(state.cell.shear_wraps == 1);
    CHECK(state.cell.shear_offset >= -2.0);
    CHECK(state.cell.shear_offset < 2.0);
}
