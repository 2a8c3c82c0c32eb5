// ed under Lees–Edwards shear (docs/theory/ed.md, "Lees–Edwards shear"):
//   - a grain crossing the gradient face: shifted by −Δ(t) along x, its x velocity lowered by
//     γ̇ L_1, its image counts those of Cell::wrap (its unwrapped path a straight line);
//   - the next collision found by ed against brute force over every pair and image of the
//     sheared cell, from offsets 0 and L_0/2 on, collision after collision;
//   - a dilute elastic gas sheared for a long time keeps u = γ̇ y and heats by −σ_xy γ̇ V, the
//     boundary work; no grain is lost or listed twice;
//   - the same bits with and without renumbering; refusals (lists, strain rates, stress axes).
#include "core/errors.hpp"
#include "solvers/ed/event_driven.hpp"
#include "solvers/registry.hpp"

#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

using namespace grains;

namespace {

// An elastic, smooth sheared cell [0, L0) × [0, L1) (× [0, L0) in 3D).
template <int D>
Scene<D> le_ed_cell(double L0, double L1, double shear_rate) {
    Scene<D> s;
    s.box.defined = true;
    s.box.lower = Vec<D>::Zero();
    s.box.upper = Vec<D>::Constant(L0);
    s.box.upper[1] = L1;
    s.box.periodic.fill(true);
    s.cell.defined = true;
    s.cell.shear_rate = shear_rate;
    s.law.restitution = 1.0;
    s.ed.frame_collisions = 64;
    s.duration = 1.0;
    s.output_interval = 1.0;
    return s;
}

// Grains of diameters in [0.8, 1.2] at random, without overlaps, random velocities in
// [−1, 1]^D.
template <int D>
void le_ed_fill(Scene<D>& s, std::size_t count, std::uint64_t seed) {
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<double> unit(0.0, 1.0);
    std::vector<Vec<D>> x;
    std::vector<double> d;
    while (x.size() < count) {
        Vec<D> p;
        for (int a = 0; a < D; ++a) {
            p[a] = s.box.lower[a] + unit(rng) * (s.box.upper[a] - s.box.lower[a]);
        }
        const double di = 0.8 + 0.4 * unit(rng);
        bool free = true;
        for (std::size_t k = 0; k < x.size() && free; ++k) {
            Vec<D> l = p - x[k];
            for (int a = 0; a < D; ++a) {
                const double L = s.box.upper[a] - s.box.lower[a];
                l[a] -= L * std::nearbyint(l[a] / L);
            }
            free = l.norm() > 0.5 * (di + d[k]) + 0.05;
        }
        if (free) {
            x.push_back(p);
            d.push_back(di);
        }
    }
    for (std::size_t k = 0; k < count; ++k) {
        Vec<D> v;
        for (int a = 0; a < D; ++a) {
            v[a] = 2.0 * unit(rng) - 1.0;
        }
        add_grain<D>(s, x[k], v, d[k], 1.0);
    }
}

// Δ(t) = γ̇ L_1 t wrapped into [−L_0/2, L_0/2), computed here independently of the engine.
double le_ed_offset(double speed, double t, double L0) {
    const double total = speed * t;
    double delta = std::fmod(total + 0.5 * L0, L0);
    if (delta < 0.0) {
        delta += L0;
    }
    return delta - 0.5 * L0;
}

struct LeCollision {
    double tau = std::numeric_limits<double>::infinity();
    std::size_t i = 0, j = 0;
    int s0 = 0, s1 = 0;
};

// The earliest collision from a state at time t by brute force: every pair i < j, every image
// s_1 ∈ {−1, 0, 1}, s_0 ∈ {−2, …, 2} at x_j − x_i + s ⊙ L + s_1 Δ e_0 moving at
// v_j − v_i + s_1 γ̇ L_1 e_0 (and s_2 ∈ {−1, 0, 1} in 3D), straight lines.
template <int D>
LeCollision le_ed_brute_force(const Scene<D>& s, const State<D>& st, double t) {
    const Vec<D> L = s.box.upper - s.box.lower;
    const double speed = s.cell.shear_rate * L[1];
    const double delta = le_ed_offset(speed, t, L[0]);
    LeCollision best;
    for (std::size_t i = 0; i < st.size(); ++i) {
        for (std::size_t j = i + 1; j < st.size(); ++j) {
            const double sigma = 0.5 * (s.grains.diameter[i] + s.grains.diameter[j]);
            for (int s2 = (D == 3 ? -1 : 0); s2 <= (D == 3 ? 1 : 0); ++s2) {
                for (int s1 = -1; s1 <= 1; ++s1) {
                    for (int s0 = -2; s0 <= 2; ++s0) {
                        Vec<D> l = st.position[j] - st.position[i];
                        Vec<D> u = st.velocity[j] - st.velocity[i];
                        l[0] += s0 * L[0] + s1 * delta;
                        l[1] += s1 * L[1];
                        if constexpr (D == 3) {
                            l[2] += s2 * L[2];
                        }
                        u[0] += s1 * speed;
                        const double b = l.dot(u);
                        const double c = l.squaredNorm() - sigma * sigma;
                        const double disc = b * b - u.squaredNorm() * c;
                        if (!(b < 0.0) || disc < 0.0) {
                            continue;
                        }
                        const double tau = c <= 0.0 ? 0.0 : c / (-b + std::sqrt(disc));
                        if (tau < best.tau) {
                            best = {tau, i, j, s0, s1};
                        }
                    }
                }
            }
        }
    }
    return best;
}

// From time t0 on, `count` collisions one after the other: each is the brute-force earliest one
// (its time to 10⁻⁹, the pair and the image across the gradient axis). Returns how many were
// across the gradient face.
template <int D>
int le_ed_check_collisions(const Scene<D>& s, double t0, int count) {
    const EdModel<D> model = make_ed_model(s);
    ed::EdEngine<D> engine(s, model);
    engine.start();
    State<D> st = s.initial;
    engine.run_until(t0);
    double t = t0;
    int across = 0;
    for (int k = 0; k < count; ++k) {
        engine.synchronise(t, st);
        const LeCollision c = le_ed_brute_force(s, st, t);
        REQUIRE(c.tau < 1e3);
        const double at = t + c.tau;
        const std::uint64_t before = engine.counts().collisions;
        engine.run_until(at - 1e-9);
        REQUIRE(engine.counts().collisions == before);
        engine.run_until(at + 1e-9);
        REQUIRE(engine.counts().collisions == before + 1);
        ed::CollisionRecord<D> last;
        engine.for_each_record([&](const ed::CollisionRecord<D>& r) { last = r; });
        INFO("collision " << k << " at t = " << at << ", grains " << c.i << ", " << c.j
                          << ", image " << c.s0 << ", " << c.s1);
        const bool same = last.i == c.i && last.j == c.j;
        const bool swapped = last.i == c.j && last.j == c.i;
        REQUIRE((same || swapped));
        CHECK(last.shift[1] == (same ? c.s1 : -c.s1));
        across += c.s1 != 0 ? 1 : 0;
        t = at + 1e-9;
    }
    return across;
}

// Σ m |v − γ̇ (y − c_1) e_0|²/2 of a state.
template <int D>
double le_ed_peculiar(const Scene<D>& s, const State<D>& st) {
    double k = 0.0;
    const double c1 = 0.5 * (s.box.lower[1] + s.box.upper[1]);
    for (std::size_t i = 0; i < st.size(); ++i) {
        Vec<D> dv = st.velocity[i];
        dv[0] -= s.cell.shear_rate * (st.position[i][1] - c1);
        k += 0.5 * s.grains.mass[i] * dv.squaredNorm();
    }
    return k;
}

template <int D>
double le_ed_series(const EventDriven<D>& ed, const std::string& name) {
    const std::vector<std::string> names = ed.series_names();
    std::vector<double> row(names.size());
    ed.series_values(row);
    for (std::size_t k = 0; k < names.size(); ++k) {
        if (names[k] == name) {
            return row[k];
        }
    }
    FAIL("no series " << name);
    return 0.0;
}

// Every grain inside the cell, and in the engine's grid exactly once.
template <int D>
void le_ed_check_grains(const Scene<D>& s, const EventDriven<D>& ed, const State<D>& st) {
    REQUIRE(st.size() == s.grain_count());
    for (std::size_t i = 0; i < st.size(); ++i) {
        for (int a = 0; a < D; ++a) {
            REQUIRE(st.position[i][a] >= s.box.lower[a]);
            REQUIRE(st.position[i][a] < s.box.upper[a]);
        }
    }
    const ed::CellGrid<D>& grid = ed.engine().grid();
    std::vector<int> seen(st.size(), 0);
    for (std::uint32_t c = 0; c < grid.cell_count(); ++c) {
        for (std::uint32_t k = grid.first(c); k != ed::CellGrid<D>::empty; k = grid.next(k)) {
            REQUIRE(grid.cell(k) == c);
            ++seen[k];
        }
    }
    for (const int n : seen) {
        REQUIRE(n == 1);
    }
}

} // namespace

TEST_CASE("ed: a grain crossing the Lees-Edwards boundary shifts by the offset and jumps by "
          "gamma L",
          "[ed][lees_edwards]") {
    // One grain flying up at v = (0.3, 1) from (5, 7) in a 10 × 8 cell at γ̇ = 0.5 (images above
    // move at γ̇ L_1 = 4): it crosses the top at t = 1, re-enters at the bottom shifted by
    // −Δ(1) = −4 along x, with v_x = 0.3 − 4.
    Scene<2> s = le_ed_cell<2>(10.0, 8.0, 0.5);
    s.duration = 41.0;
    add_grain<2>(s, Vec<2>(5.0, 7.0), Vec<2>(0.3, 1.0), 1.0, 1.0);
    EventDriven<2> ed(s);
    State<2> st = s.initial;
    ed.start(st);
    const double balance0 = le_ed_series(ed, "energy_balance");
    ed.advance(st, 1.5);
    CHECK(st.position[0][1] == Approx(0.5).margin(1e-14));
    // x = 5 + 0.3 − 4 + (0.3 − 4) 0.5 = −0.55, wrapped to 9.45 (one period down).
    CHECK(st.position[0][0] == Approx(9.45).margin(1e-13));
    CHECK(st.velocity[0][0] == Approx(0.3 - 4.0).margin(1e-14));
    CHECK(st.velocity[0][1] == 1.0);
    CHECK(st.image[0][1] == 1);
    CHECK(st.image[0][0] == -1);
    CHECK(ed.engine().counts().crossings > 0);
    // Many crossings, Δ wrapping many times (Δ_total = 4 t): the unwrapped path
    // x_0 + n_0 L_0 + n_1 Δ_total(t), x_1 + n_1 L_1 is the straight line of the start, and
    // v_0 = 0.3 − n_1 γ̇ L_1.
    for (double t = 2.0; t <= 41.0; t += 3.0) {
        ed.advance(st, t);
        const double x0 = st.position[0][0] + 10.0 * st.image[0][0] +
                          st.image[0][1] * (st.cell.shear_offset + 10.0 * st.cell.shear_wraps);
        CHECK(st.cell.shear_offset + 10.0 * st.cell.shear_wraps == Approx(4.0 * t));
        CHECK(x0 == Approx(5.0 + 0.3 * t).margin(1e-11));
        CHECK(st.position[0][1] + 8.0 * st.image[0][1] == Approx(7.0 + t).margin(1e-12));
        CHECK(st.velocity[0][0] == Approx(0.3 - 4.0 * st.image[0][1]).margin(1e-12));
    }
    CHECK(st.image[0][1] == 6); // the sixth crossing at t = 41 exactly, the last instant
    // The kinetic energy the jumps changed is the cell's work: E_k − 𝒲 stays at E_k(0).
    CHECK(le_ed_series(ed, "energy_balance") == Approx(balance0).epsilon(1e-12));
}

namespace {

// Every image within the cutoff of every grain, at offsets Δ + δ for |δ| < margin, is in the
// grain's sheared stencil, and no (grain, image) is there twice: n grains at random in a cell
// of L, the grid's cells of side ≥ cutoff.
template <int D>
void le_ed_check_stencil(const Vec<D>& L, double cutoff, std::size_t n, double delta) {
    Box<D> box;
    box.defined = true;
    box.lower = Vec<D>::Zero();
    box.upper = L;
    box.periodic.fill(true);
    std::mt19937_64 rng(7);
    std::uniform_real_distribution<double> unit(0.0, 1.0);
    std::vector<Vec<D>> x(n);
    for (Vec<D>& p : x) {
        for (int a = 0; a < D; ++a) {
            p[a] = unit(rng) * L[a];
        }
    }
    ed::CellGrid<D> grid;
    grid.set_up(box, x, cutoff);
    for (std::uint32_t i = 0; i < n; ++i) {
        grid.insert(i, grid.cell_of_point(x[i]));
    }
    const double margin = grid.cell_size(0);
    std::array<typename ed::CellGrid<D>::ShearedNeighbour, ed::CellGrid<D>::max_sheared_stencil>
        stencil;
    for (std::uint32_t i = 0; i < n; ++i) {
        if (!grid.on_gradient_edge(grid.cell(i))) {
            continue;
        }
        const int cells = grid.sheared_stencil(grid.cell(i), delta, margin, stencil);
        REQUIRE(cells <= ed::CellGrid<D>::max_sheared_stencil);
        std::vector<std::pair<std::uint32_t, std::array<std::int32_t, D>>> listed;
        for (int c = 0; c < cells; ++c) {
            for (std::uint32_t j = grid.first(stencil[c].cell); j != ed::CellGrid<D>::empty;
                 j = grid.next(j)) {
                listed.emplace_back(j, stencil[c].shift);
            }
        }
        std::sort(listed.begin(), listed.end());
        REQUIRE(std::adjacent_find(listed.begin(), listed.end()) == listed.end());
        for (std::uint32_t j = 0; j < n; ++j) {
            for (int s2 = (D == 3 ? -1 : 0); s2 <= (D == 3 ? 1 : 0); ++s2) {
                for (int s1 = -1; s1 <= 1; ++s1) {
                    for (int s0 = -4; s0 <= 4; ++s0) {
                        std::array<std::int32_t, D> s{};
                        s[0] = s0;
                        s[1] = s1;
                        if constexpr (D == 3) {
                            s[2] = s2;
                        }
                        bool near = false;
                        for (const double d : {-0.999 * margin, 0.0, 0.999 * margin}) {
                            Vec<D> l = x[j] - x[i];
                            for (int a = 0; a < D; ++a) {
                                l[a] += s[a] * L[a];
                            }
                            l[0] += s1 * (delta + d);
                            near = near || l.norm() < cutoff;
                        }
                        if (near && !(j == i && s0 == 0 && s1 == 0 && s2 == 0)) {
                            INFO("grain " << i << ", " << j << " image " << s0 << ", " << s1
                                          << ", Δ = " << delta);
                            REQUIRE(std::binary_search(listed.begin(), listed.end(),
                                                       std::make_pair(j, s)));
                        }
                    }
                }
            }
        }
    }
}

} // namespace

TEST_CASE("ed: sheared cell stencils hold every near image once, at any offset",
          "[ed][lees_edwards][cells]") {
    for (const double f : {0.0, -0.5, 0.5 - 1e-15, 0.25, -0.123, 0.4999}) {
        le_ed_check_stencil<2>(Vec<2>(10.0, 8.0), 1.0, 200, f * 10.0);
        // One and two cells along the flow axis: a column's image several periods away.
        le_ed_check_stencil<2>(Vec<2>(2.5, 6.0), 1.2, 30, f * 2.5);
        le_ed_check_stencil<2>(Vec<2>(1.5, 3.0), 1.2, 8, f * 1.5);
        le_ed_check_stencil<3>(Vec<3>(6.0, 5.0, 4.0), 1.0, 200, f * 6.0);
    }
}

TEST_CASE("ed: the next collision across the sheared boundary is the brute-force earliest",
          "[ed][lees_edwards]") {
    // 10 × 8, γ̇ L_1 = 5 (images across the gradient axis faster than the grains): Δ(1) = 5
    // wraps to −L_0/2 exactly, Δ(2) = 0 after one period, Δ(0.55) = 2.75.
    Scene<2> s = le_ed_cell<2>(10.0, 8.0, 0.625);
    le_ed_fill<2>(s, 22, 3);
    int across = 0;
    for (const double t0 : {0.0, 1.0, 2.0, 0.55}) {
        INFO("from t = " << t0 << ", Δ = " << le_ed_offset(5.0, t0, 10.0));
        across += le_ed_check_collisions<2>(s, t0, 40);
    }
    CHECK(across >= 10);
    Scene<3> s3 = le_ed_cell<3>(6.0, 5.0, 1.0);
    le_ed_fill<3>(s3, 40, 4);
    across = 0;
    for (const double t0 : {0.0, 0.6, 1.2}) { // Δ = 0, −L_0/2 (3 wraps to −3), 0
        across += le_ed_check_collisions<3>(s3, t0, 40);
    }
    CHECK(across >= 5);
}

TEST_CASE("ed: a sheared elastic gas keeps u = gamma y and heats by the boundary work",
          "[ed][lees_edwards]") {
    // 300 disks (d = 0.8–1.2) in 50 × 50, φ ≈ 0.1, T ≈ 1/3 at the start, γ̇ = 0.02: the mean
    // flow spans ±0.5 across the cell, started in place (initial_mean_flow).
    Scene<2> s = le_ed_cell<2>(50.0, 50.0, 0.02);
    le_ed_fill<2>(s, 300, 11);
    s.cell.initial_mean_flow = true;
    s.ed.frame_collisions = 0;
    const double dt = 2.0;
    s.duration = 400.0;
    s.output_interval = dt;
    EventDriven<2> ed(s);
    State<2> st = s.initial;
    ed.start(st);
    const double balance0 = le_ed_series(ed, "energy_balance");
    const double kp0 = le_ed_peculiar(s, st);
    double heating = 0.0; // −γ̇ V Σ σ_xy Δt
    std::vector<double> slopes;
    for (double t = dt; t <= s.duration + 1e-9; t += dt) {
        ed.advance(st, t);
        heating -= s.cell.shear_rate * 2500.0 * le_ed_series(ed, "virial_shear_stress_xy") * dt;
        // Least-squares slope of v_x against y over the grains.
        double ym = 0.0, vm = 0.0;
        for (std::size_t i = 0; i < st.size(); ++i) {
            ym += st.position[i][1];
            vm += st.velocity[i][0];
        }
        ym /= static_cast<double>(st.size());
        vm /= static_cast<double>(st.size());
        double syy = 0.0, syv = 0.0;
        for (std::size_t i = 0; i < st.size(); ++i) {
            syy += (st.position[i][1] - ym) * (st.position[i][1] - ym);
            syv += (st.position[i][1] - ym) * (st.velocity[i][0] - vm);
        }
        slopes.push_back(syv / syy);
    }
    le_ed_check_grains(s, ed, st);
    const ed::EdCounts& c = ed.engine().counts();
    INFO(c.collisions << " collisions, " << c.crossings << " crossings, " << c.shear_checks
                      << " shear checks");
    CHECK(c.collisions > 15000);
    // Slope: the mean of 10 block means (20 frames, 40 time units each: several collision
    // times, so nearly independent), within 4 standard errors; the error itself a tenth of γ̇.
    const std::size_t blocks = 10, per = slopes.size() / blocks;
    std::vector<double> means(blocks, 0.0);
    for (std::size_t b = 0; b < blocks; ++b) {
        for (std::size_t k = 0; k < per; ++k) {
            means[b] += slopes[b * per + k] / static_cast<double>(per);
        }
    }
    double mean = 0.0, var = 0.0;
    for (const double m : means) {
        mean += m / blocks;
    }
    for (const double m : means) {
        var += (m - mean) * (m - mean) / (blocks - 1);
    }
    const double error = std::sqrt(var / blocks);
    INFO("slope " << mean << " ± " << error << " (γ̇ = 0.02)");
    CHECK(std::abs(mean - 0.02) < 4.0 * error);
    CHECK(error < 0.002);
    // Energy: E_k − 𝒲 constant (elastic); the peculiar energy gained is −γ̇ V ∫ σ_xy dt to
    // round-off (the closed-form integrals and the collisional sums); 𝒲 differs from it by
    // the change of Σ m δv·u + m u²/2 only, a few units against a gain of tens.
    CHECK(le_ed_series(ed, "energy_balance") == Approx(balance0).epsilon(1e-11));
    const double gain = le_ed_peculiar(s, st) - kp0;
    INFO("peculiar gain " << gain << ", heating " << heating << ", work "
                          << ed.engine().boundary_work() << ", K_p(0) " << kp0);
    CHECK(gain == Approx(heating).epsilon(1e-9));
    CHECK(heating > 0.2 * kp0);
    CHECK(ed.engine().boundary_work() == Approx(heating).epsilon(0.15));
    CHECK(le_ed_series(ed, "virial_pressure") > 0.0);
}

TEST_CASE("ed: sheared runs give the same bits with and without renumbering",
          "[ed][lees_edwards]") {
    auto check = []<int D>(double L, std::size_t count) {
        Scene<D> a = le_ed_cell<D>(L, L, 0.3);
        le_ed_fill<D>(a, count, 21);
        a.cell.initial_mean_flow = true;
        a.law.restitution = 0.9;
        a.law.friction = 0.3;
        a.law.tangential_restitution = 0.2;
        a.ed.tc = 1e-3;
        a.ed.renumber_every = 0;
        Scene<D> b = a;
        b.ed.renumber_every = 1;
        EventDriven<D> ea(a), eb(b);
        State<D> sa = a.initial, sb = b.initial;
        ea.start(sa);
        eb.start(sb);
        for (double t = 1.0; t <= 6.0; t += 1.0) {
            ea.advance(sa, t);
            eb.advance(sb, t);
            for (std::size_t i = 0; i < a.grain_count(); ++i) {
                REQUIRE(sa.position[i] == sb.position[i]);
                REQUIRE(sa.velocity[i] == sb.velocity[i]);
                REQUIRE(sa.image[i] == sb.image[i]);
            }
            REQUIRE(le_ed_series(ea, "virial_shear_stress_xy") ==
                    le_ed_series(eb, "virial_shear_stress_xy"));
            REQUIRE(le_ed_series(ea, "energy_balance") == le_ed_series(eb, "energy_balance"));
        }
        le_ed_check_grains(a, ea, sa);
        CHECK(eb.engine().renumberings() > 3);
        CHECK(ea.engine().counts().events == eb.engine().counts().events);
        CHECK(ea.engine().boundary_work() != 0.0);
    };
    check.template operator()<2>(12.0, 60);
    check.template operator()<3>(7.0, 80);
}

TEST_CASE("ed: Lees-Edwards refusals and choices", "[ed][lees_edwards]") {
    Scene<2> s = le_ed_cell<2>(10.0, 10.0, 0.1);
    add_grain<2>(s, Vec<2>(5.0, 5.0), Vec<2>(0.1, 0.2), 1.0, 1.0);
    CHECK(make_ed_model(s).lists == false);
    CHECK(cannot_run<2>("ed", s).empty());
    Scene<2> lists = s;
    lists.ed.neighbours = EdNeighbours::lists;
    CHECK_THROWS_WITH(EventDriven<2>(lists), Catch::Contains("cell lists only"));
    Scene<2> rate = s;
    rate.cell.strain_rate = Vec<2>(0.01, -0.01);
    CHECK_THAT(cannot_run<2>("ed", rate), Catch::Contains("constant volume"));
    Scene<2> stress = s;
    stress.cell.control = {CellControl::stress, CellControl::strain_rate};
    stress.cell.stress_viscosity = 1.0;
    CHECK_THAT(cannot_run<2>("ed", stress), Catch::Contains("stress axis"));
    Scene<2> gravity = s;
    gravity.gravity = Vec<2>(0.0, -1.0);
    CHECK_THAT(cannot_run<2>("ed", gravity), Catch::Contains("gravity"));
}
