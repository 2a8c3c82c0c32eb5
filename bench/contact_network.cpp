// Upkeep of the contact network on ~10^5 grains, 2D and 3D: what it costs per step beside the
// force work of a step.
//
// Scene. Grains of diameter 1 on a close-packed lattice of spacing 0.95 (triangular in 2D, FCC in
// 3D) with a jitter of ±0.01 per coordinate, periodic along x (and z in 3D), between two walls
// normal to y. Lattice sites are the integer points with an even coordinate sum (units
// 0.95 · (1/2, √3/2) in 2D, 0.95/√2 in 3D), so the lattice bonds are generated directly: (2, 0),
// (1, ±1) in 2D, the six (1, ±1, 0)-type vectors with a positive first nonzero entry in 3D. The
// neighbour search is not used. Bonds are the candidates; a
// fraction of them touch (2/3 in 2D, 1/2 in 3D: z ≈ 4 and 6, as in dense packings) and from one
// step to the next each contact opens with probability 5 % while closed bonds close at the rate
// that keeps the count steady, so ~95 % of the contacts survive each update. Image counters are
// random in −2 … 2 on periodic axes, as after a long run.
//
// Timed, per step (median over the steps, after one untimed step):
//   keys        contact_keys_from_candidates over all bonds, keeping the touching ones
//   update      ContactNetwork::update (check and merge, in-place carry of force, history and
//               status, normal and gap reset to NaN)
//   carry       ContactNetwork::carry of one method array of doubles
//   graph       the Boost CSR graph build (lazy, first graph() call after the update)
//   components  find_components, without and with a mask (90 % of contacts active)
//   rattlers    force_bearing_mask + remove_rattlers, k = D + 1 and k = 2, graph already built
//   force pass  one linear-spring force evaluation: for every contact, the branch vector from
//               positions and the raw shift, gap, normal, f = k_n max(−g, 0) n written to the
//               network, and ±f added to the two grains' force sums. No tangential force, damping
//               or integration: a lower bound on the force work of a real step, so the upkeep
//               fractions printed are upper bounds.
// and, for the choices in docs/contact-network.md, two alternatives to find_components: a BFS on
// the Boost CSR graph (once built), and boost::connected_components on an undirected
// adjacency_list built from the grain–grain contacts (build included).
//
// Usage: grains_bench_contact_network [grains (default 100000)] [steps (default 15)]
#include "core/contact_network.hpp"
#include "core/contact_components.hpp"
#include "core/packing_measures.hpp"

#include <boost/graph/adjacency_list.hpp>
#include <boost/graph/connected_components.hpp>
#include <boost/range/iterator_range.hpp>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <random>
#include <span>
#include <string>
#include <tuple>
#include <vector>

using namespace grains;

namespace {

// A bond of the lattice, in the neighbour search's CandidatePair form plus its contact state.
struct Bond {
    std::uint32_t i, j;
    std::array<std::int8_t, 3> shift;
    bool touching;
};
struct WallBond {
    std::uint32_t grain, wall;
};

template <int D>
struct Lattice {
    std::array<int, D> extent{};  // integer grid points per axis (even on periodic axes)
    std::vector<Vec<D>> position; // jittered, wrapped
    std::vector<ImageCount<D>> image;
    std::vector<Bond> bonds;     // sorted by (i, j, shift)
    std::vector<WallBond> walls; // sorted by (grain, wall)
    Box<D> box;
    std::array<Wall<D>, 2> wall;
};

// Nearest-neighbour distance: 0.95 diameters, so that touching bonds overlap by 0.05 ± jitter.
constexpr double spacing = 0.95;

template <int D>
Vec<D> unit_lengths() {
    if constexpr (D == 2) {
        return spacing * Vec<2>(0.5, std::sqrt(3.0) / 2.0);
    } else {
        return Vec<3>::Constant(spacing / std::sqrt(2.0));
    }
}

template <int D>
std::vector<std::array<int, D>> half_neighbours() {
    if constexpr (D == 2) {
        return {{2, 0}, {1, 1}, {1, -1}};
    } else {
        return {{1, 1, 0}, {1, -1, 0}, {1, 0, 1}, {1, 0, -1}, {0, 1, 1}, {0, 1, -1}};
    }
}

// Grid points per axis for about `grains` sites; x (and z) even so that parity survives the wrap.
template <int D>
std::array<int, D> extent_for(std::size_t grains) {
    std::array<int, D> e{};
    if constexpr (D == 2) {
        // sites = ex · ey / 2 with a square box: ex · 1/2 ≈ ey · √3/2
        const double ey = std::sqrt(static_cast<double>(grains) * 2.0 / std::sqrt(3.0));
        e[1] = static_cast<int>(std::lround(ey));
        e[0] = 2 * static_cast<int>(std::lround(static_cast<double>(grains) / e[1]));
    } else {
        const int m = static_cast<int>(std::lround(std::cbrt(static_cast<double>(grains) / 4.0)));
        e = {2 * m, 2 * m, 2 * m};
    }
    return e;
}

template <int D>
Lattice<D> make_lattice(std::size_t grains, std::mt19937_64& rng) {
    Lattice<D> L;
    L.extent = extent_for<D>(grains);
    const Vec<D> u = unit_lengths<D>();
    auto periodic = [](int a) { return a != 1; }; // y is bounded by walls
    // site index of grid point X (even coordinate sum): row-major with x fastest, halved
    auto index = [&](const std::array<int, D>& X) {
        std::size_t row = 0;
        for (int a = D - 1; a >= 1; --a) {
            row = row * static_cast<std::size_t>(L.extent[a]) + static_cast<std::size_t>(X[a]);
        }
        return static_cast<std::uint32_t>(
            (row * static_cast<std::size_t>(L.extent[0]) + static_cast<std::size_t>(X[0])) / 2);
    };
    std::uniform_real_distribution<double> jitter(-0.01, 0.01);
    std::uniform_int_distribution<int> wraps(-2, 2);
    L.box.defined = true;
    for (int a = 0; a < D; ++a) {
        L.box.periodic[a] = periodic(a);
        L.box.lower[a] = -0.5 * u[a];
        L.box.upper[a] = (L.extent[a] - 0.5) * u[a];
    }
    // Walls half a spacing below the first row and above the last: rows 0 and last press on them.
    L.wall[0].point = Vec<D>::Zero();
    L.wall[0].point[1] = -0.5 * spacing;
    L.wall[0].normal = Vec<D>::UnitY();
    L.wall[1].point = Vec<D>::Zero();
    L.wall[1].point[1] = (L.extent[1] - 1) * u[1] + 0.5 * spacing;
    L.wall[1].normal = -Vec<D>::UnitY();

    std::size_t total = 1;
    for (int a = 0; a < D; ++a) {
        total *= static_cast<std::size_t>(L.extent[a]);
    }
    L.position.resize(total / 2);
    L.image.resize(total / 2);
    const auto offsets = half_neighbours<D>();
    std::array<int, D> X{};
    for (std::size_t flat = 0; flat < total; ++flat) {
        std::size_t r = flat;
        int sum = 0;
        for (int a = 0; a < D; ++a) {
            X[a] = static_cast<int>(r % static_cast<std::size_t>(L.extent[a]));
            r /= static_cast<std::size_t>(L.extent[a]);
            sum += X[a];
        }
        if (sum % 2 != 0) {
            continue;
        }
        const std::uint32_t i = index(X);
        for (int a = 0; a < D; ++a) {
            L.position[i][a] = X[a] * u[a] + jitter(rng);
            L.image[i][a] = periodic(a) ? wraps(rng) : 0;
        }
        for (const auto& d : offsets) {
            std::array<int, D> Y{};
            std::array<std::int8_t, 3> shift{};
            bool inside = true;
            for (int a = 0; a < D; ++a) {
                Y[a] = X[a] + d[a];
                if (Y[a] < 0 || Y[a] >= L.extent[a]) {
                    if (!periodic(a)) {
                        inside = false;
                        break;
                    }
                    const int w = Y[a] < 0 ? -1 : 1;
                    Y[a] -= w * L.extent[a];
                    shift[a] = static_cast<std::int8_t>(w);
                }
            }
            if (!inside) {
                continue;
            }
            std::uint32_t p = i;
            std::uint32_t q = index(Y);
            if (p > q) {
                std::swap(p, q);
                for (auto& s : shift) {
                    s = static_cast<std::int8_t>(-s);
                }
            }
            L.bonds.push_back(Bond{p, q, shift, false});
        }
        if (X[1] == 0) {
            L.walls.push_back(WallBond{i, 0});
        }
        if (X[1] == L.extent[1] - 1) {
            L.walls.push_back(WallBond{i, 1});
        }
    }
    std::sort(L.bonds.begin(), L.bonds.end(), [](const Bond& a, const Bond& b) {
        return std::tie(a.i, a.j, a.shift) < std::tie(b.i, b.j, b.shift);
    });
    std::sort(L.walls.begin(), L.walls.end(), [](const WallBond& a, const WallBond& b) {
        return std::tie(a.grain, a.wall) < std::tie(b.grain, b.wall);
    });
    return L;
}

// One step of contact turnover: a contact opens with probability `leave`; a closed bond closes
// with the probability that keeps the touching fraction at `fraction`.
void evolve(std::vector<Bond>& bonds, double fraction, double leave, std::mt19937_64& rng) {
    std::uniform_real_distribution<double> u(0.0, 1.0);
    const double join = leave * fraction / (1.0 - fraction);
    for (Bond& b : bonds) {
        b.touching = u(rng) < (b.touching ? 1.0 - leave : join);
    }
}

double now_seconds() {
    return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch())
        .count();
}

struct Samples {
    std::vector<double> t;
    double median() const {
        std::vector<double> s = t;
        std::sort(s.begin(), s.end());
        return s.empty() ? 0.0 : s[s.size() / 2];
    }
};

template <class F>
void timed(Samples& s, F&& f) {
    const double t0 = now_seconds();
    f();
    s.t.push_back(now_seconds() - t0);
}

// The stand-in for a step's force work (see the header).
template <int D>
void spring_forces(const Lattice<D>& L, ContactNetwork<D>& net, std::vector<Vec<D>>& grain_force) {
    constexpr double kn = 1.0e4;
    constexpr double radius = 0.5;
    const std::span<const ContactKey> keys = net.keys();
    const std::span<Vec<D>> normal = net.normal();
    const std::span<double> gap = net.gap();
    const std::span<Vec<D>> force = net.force();
    const std::size_t n = L.position.size();
    std::fill(grain_force.begin(), grain_force.end(), Vec<D>::Zero());
    for (std::size_t c = 0; c < keys.size(); ++c) {
        const ContactKey& k = keys[c];
        const Vec<D>& xi = L.position[k.i];
        Vec<D> nrm;
        double g;
        if (k.j < n) {
            const Vec<D> l =
                L.position[k.j] +
                L.box.offset(contact_shift<D>(k, std::span<const ImageCount<D>>(L.image))) - xi;
            const double dist = l.norm();
            nrm = l / dist;
            g = dist - 2.0 * radius;
        } else {
            const Wall<D>& w = L.wall[k.j - n];
            nrm = -w.normal;
            g = (xi - w.point).dot(w.normal) - radius;
        }
        const Vec<D> f = (kn * std::max(-g, 0.0)) * nrm;
        normal[c] = nrm;
        gap[c] = g;
        force[c] = f;
        grain_force[k.i] -= f;
        if (k.j < n) {
            grain_force[k.j] += f;
        }
    }
}

// BFS on the Boost CSR graph over grain–grain contacts in the mask: the alternative to disjoint
// sets, for the comparison in docs/contact-network.md.
template <int D>
std::size_t bfs_components(const ContactNetwork<D>& net, std::span<const std::uint8_t> mask,
                           std::vector<std::uint32_t>& label, std::vector<std::uint32_t>& queue) {
    const ContactGraph& g = net.graph();
    const auto index = get(boost::edge_index, g);
    const std::uint32_t n = static_cast<std::uint32_t>(net.grain_count());
    constexpr std::uint32_t none = 0xffffffffu;
    label.assign(n, none);
    queue.resize(n);
    std::uint32_t count = 0;
    for (std::uint32_t s = 0; s < n; ++s) {
        if (label[s] != none) {
            continue;
        }
        std::size_t head = 0;
        std::size_t tail = 0;
        queue[tail++] = s;
        label[s] = count;
        while (head < tail) {
            const std::uint32_t v = queue[head++];
            auto visit = [&](std::uint32_t w, std::size_t c) {
                if (w < n && mask[c] != 0 && label[w] == none) {
                    label[w] = count;
                    queue[tail++] = w;
                }
            };
            for (const auto e : boost::make_iterator_range(out_edges(v, g))) {
                visit(target(e, g), get(index, e));
            }
            for (const auto e : boost::make_iterator_range(in_edges(v, g))) {
                visit(source(e, g), get(index, e));
            }
        }
        ++count;
    }
    return count;
}

template <int D>
void run(std::size_t grains, int steps) {
    std::mt19937_64 rng(20261213 + D);
    Lattice<D> L = make_lattice<D>(grains, rng);
    const std::size_t n = L.position.size();
    const double fraction = D == 2 ? 2.0 / 3.0 : 0.5;
    constexpr double leave = 0.05;
    std::uniform_real_distribution<double> u(0.0, 1.0);
    for (Bond& b : L.bonds) {
        b.touching = u(rng) < fraction;
    }

    ContactNetwork<D> net(n, 2);
    std::vector<ContactKey> keys;
    std::vector<double> method_array;
    std::vector<Vec<D>> grain_force(n);
    ContactComponents cc;
    std::vector<std::uint8_t> active;
    std::vector<std::uint8_t> bearing;
    RattlerAnalysis rattlers;
    std::vector<std::uint32_t> bfs_label;
    std::vector<std::uint32_t> bfs_queue;
    const auto keep = [](const Bond& b) { return b.touching; };
    const std::span<const ImageCount<D>> image(L.image);

    Samples t_keys, t_update, t_carry, t_graph, t_cc, t_cc_mask, t_ratt_f, t_ratt_2, t_force, t_bfs,
        t_adj;
    double survived = 0.0;
    std::size_t contacts = 0;
    std::size_t wall_contacts = 0;
    double z_frictionless = 0.0;
    double z_frictional = 0.0;
    double rattler_frictionless = 0.0;
    double rattler_frictional = 0.0;
    std::size_t components = 0;
    std::size_t components_mask = 0;
    for (int step = 0; step <= steps; ++step) {
        const bool record = step > 0; // the first step fills the buffers, untimed
        Samples scratch;
        auto pick = [&](Samples& s) -> Samples& { return record ? s : scratch; };
        timed(pick(t_keys),
              [&] { contact_keys_from_candidates<D>(L.bonds, L.walls, image, 2, keys, keep); });
        const std::size_t before = net.size();
        ContactTurnover turnover;
        timed(pick(t_update), [&] { turnover = net.update(keys); });
        if (record) {
            survived += static_cast<double>(turnover.kept) / static_cast<double>(before);
        }
        timed(pick(t_carry), [&] { net.carry(method_array, 0.0); });
        timed(pick(t_force), [&] { spring_forces<D>(L, net, grain_force); });
        timed(pick(t_graph), [&] { net.graph(); });
        timed(pick(t_cc), [&] { find_components(net, cc); });
        components = cc.count();
        active.resize(net.size());
        for (auto& a : active) {
            a = u(rng) < 0.9 ? 1 : 0;
        }
        timed(pick(t_cc_mask), [&] { find_components(net, cc, active); });
        components_mask = cc.count();
        timed(pick(t_ratt_f), [&] {
            force_bearing_mask(net, 1e-9, bearing);
            remove_rattlers(net, bearing, D + 1, rattlers);
        });
        z_frictionless = rattlers.coordination();
        rattler_frictionless = rattlers.rattler_fraction();
        timed(pick(t_ratt_2), [&] {
            force_bearing_mask(net, 1e-9, bearing);
            remove_rattlers(net, bearing, 2, rattlers);
        });
        z_frictional = rattlers.coordination();
        rattler_frictional = rattlers.rattler_fraction();
        contacts = net.size();
        wall_contacts = 0;
        for (std::size_t c = 0; c < net.size(); ++c) {
            wall_contacts += net.is_wall_contact(c) ? 1 : 0;
        }
        evolve(L.bonds, fraction, leave, rng);
    }

    // Alternatives to find_components, timed apart so that their allocations do not disturb
    // the figures above. The BFS runs on a built graph: its total is this row + "graph build".
    for (int rep = 0; rep < steps; ++rep) {
        net.update(net.keys()); // the same list: only invalidates the graph
        net.graph();            // its build is the "graph build" row
        timed(t_bfs, [&] {
            const std::size_t k = bfs_components(net, active, bfs_label, bfs_queue);
            if (k != components_mask) {
                std::fprintf(stderr, "BFS found %zu components, disjoint sets %zu\n", k,
                             components_mask);
                std::exit(1);
            }
        });
        timed(t_adj, [&] {
            boost::adjacency_list<boost::vecS, boost::vecS, boost::undirectedS> g(n);
            for (std::size_t c = 0; c < net.size(); ++c) {
                if (net.keys()[c].j < n && active[c] != 0) {
                    add_edge(net.keys()[c].i, net.keys()[c].j, g);
                }
            }
            std::vector<std::uint32_t> label(n);
            const auto k = static_cast<std::size_t>(boost::connected_components(g, label.data()));
            if (k != components_mask) {
                std::fprintf(stderr, "connected_components found %zu, disjoint sets %zu\n", k,
                             components_mask);
                std::exit(1);
            }
        });
    }

    const double force = t_force.median();
    std::printf("\nD = %d: %zu grains, %zu bonds (candidates), %zu contacts (%zu with walls), "
                "%.1f %% kept per update, %d steps\n",
                D, n, L.bonds.size() + L.walls.size(), contacts, wall_contacts,
                100.0 * survived / steps, steps);
    std::printf("  components %zu (all contacts), %zu (90 %% active)\n", components,
                components_mask);
    std::printf("  z* = %.3f, rattlers %.2f %% (k = %d);  z* = %.3f, rattlers %.2f %% (k = 2)\n",
                z_frictionless, 100.0 * rattler_frictionless, D + 1, z_frictional,
                100.0 * rattler_frictional);
    std::printf("  %-44s %10s %12s %12s\n", "operation", "ms", "ns/contact", "/ force pass");
    auto row = [&](const char* name, const Samples& s) {
        const double t = s.median();
        std::printf("  %-44s %10.3f %12.2f %12.3f\n", name, 1e3 * t,
                    1e9 * t / static_cast<double>(contacts), t / force);
    };
    row("keys from candidates (all bonds, filtered)", t_keys);
    row("update (merge, carry 3 arrays, reset geometry)", t_update);
    row("carry of one method array (double)", t_carry);
    row("graph build (Boost CSR, bidirectional)", t_graph);
    row("components (disjoint sets)", t_cc);
    row("components, 90 % mask (disjoint sets)", t_cc_mask);
    row("rattlers k = D + 1 (mask + removal)", t_ratt_f);
    row("rattlers k = 2 (mask + removal)", t_ratt_2);
    row("force pass (linear spring, stand-in)", t_force);
    row("alt: components by BFS on the built CSR", t_bfs);
    row("alt: boost::connected_components (+ adj.)", t_adj);
    const double detection = t_keys.median() + t_update.median() + t_carry.median();
    std::printf("  upkeep per detection, keys + update + carry:              %.3f force passes\n",
                detection / force);
    std::printf("  the same + masked components (a cd step's sub-problems):  %.3f force passes\n",
                (detection + t_cc_mask.median()) / force);
}

} // namespace

int main(int argc, char** argv) {
    const std::size_t grains = argc > 1 ? std::strtoull(argv[1], nullptr, 10) : 100000;
    const int steps = argc > 2 ? std::atoi(argv[2]) : 15;
    if (grains < 100 || steps < 1) {
        std::fprintf(stderr, "usage: %s [grains >= 100] [steps >= 1]\n", argv[0]);
        return 1;
    }
    std::printf("contact network upkeep, median of %d steps, times per step\n", steps);
    run<2>(grains, steps);
    run<3>(grains, steps);
    return 0;
}
