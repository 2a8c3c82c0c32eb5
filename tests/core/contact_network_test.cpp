#include "core/boundary.hpp"
#include "core/contact_network.hpp"
#include "tests/support/contact_keys.hpp"

#include <catch2/catch.hpp>

#include <boost/range/iterator_range.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <limits>
#include <map>
#include <random>
#include <stdexcept>
#include <vector>

using namespace grains;

using grains::test::key;

namespace {

// The neighbour search's candidate types, field for field (core/neighbour_search.hpp).
struct Pair {
    std::uint32_t i, j;
    std::array<std::int8_t, 3> shift;
};
struct WallPair {
    std::uint32_t grain, wall;
};

// Gives every contact distinct data, as a method would after measuring it.
template <int D>
void stamp(ContactNetwork<D>& net, double base) {
    for (std::size_t c = 0; c < net.size(); ++c) {
        const double v = base + static_cast<double>(c);
        net.normal()[c] = Vec<D>::Constant(v);
        net.gap()[c] = -v;
        net.force()[c] = Vec<D>::Constant(2.0 * v);
        net.tangential_history()[c] = Vec<D>::Constant(3.0 * v);
        net.status()[c] = c % 2 == 0 ? ContactStatus::sticking : ContactStatus::sliding;
    }
}

// A new contact: zero force and history, open.
template <int D>
bool is_fresh(const ContactNetwork<D>& net, std::size_t c) {
    return net.force()[c] == Vec<D>::Zero() && net.tangential_history()[c] == Vec<D>::Zero() &&
           net.status()[c] == ContactStatus::open;
}

// Normal and gap after an update, before the method measures them.
template <int D>
bool is_unmeasured(const ContactNetwork<D>& net, std::size_t c) {
    return net.normal()[c].array().isNaN().all() && std::isnan(net.gap()[c]);
}

} // namespace

TEST_CASE("first update: every contact is new and starts open with zero force", "[core][network]") {
    ContactNetwork<2> net(4, 1);
    const std::vector<ContactKey> keys{key(0, 1), key(0, 4), key(1, 2), key(2, 3)};
    const ContactTurnover t = net.update(keys);
    CHECK(t.kept == 0);
    CHECK(t.created == 4);
    CHECK(t.removed == 0);
    REQUIRE(net.size() == 4);
    CHECK(net.previous_size() == 0);
    for (std::size_t c = 0; c < 4; ++c) {
        CHECK(net.previous_index()[c] == ContactNetwork<2>::no_previous);
        CHECK(is_fresh(net, c));
        CHECK(is_unmeasured(net, c));
        CHECK(net.keys()[c] == keys[c]);
    }
    CHECK(net.is_wall_contact(1));
    CHECK_FALSE(net.is_wall_contact(0));
}

TEST_CASE("surviving contacts keep their data, new ones are reset", "[core][network]") {
    ContactNetwork<3> net(4, 0);
    net.update(std::vector<ContactKey>{key(0, 1), key(0, 2), key(1, 2), key(1, 3)});
    stamp(net, 10.0); // contact c gets 10 + c
    const ContactTurnover t =
        net.update(std::vector<ContactKey>{key(0, 2), key(0, 3), key(1, 3), key(2, 3)});
    CHECK(t.kept == 2);
    CHECK(t.created == 2);
    CHECK(t.removed == 2);
    REQUIRE(net.size() == 4);
    CHECK(net.previous_size() == 4);
    const std::vector<std::int32_t> expected{1, -1, 3, -1};
    for (std::size_t c = 0; c < 4; ++c) {
        CHECK(net.previous_index()[c] == expected[c]);
    }
    // (0, 2) was contact 1: value 11, status sliding; (1, 3) was contact 3: value 13, sliding.
    CHECK(net.force()[0] == Vec<3>::Constant(22.0));
    CHECK(net.tangential_history()[0] == Vec<3>::Constant(33.0));
    CHECK(net.status()[0] == ContactStatus::sliding);
    CHECK(net.force()[2] == Vec<3>::Constant(26.0));
    CHECK(is_fresh(net, 1));
    CHECK(is_fresh(net, 3));
    // the normal is carried (the tangential transport reads it), the gap is measured anew
    CHECK(net.normal()[0] == Vec<3>::Constant(11.0));
    CHECK(net.normal()[2] == Vec<3>::Constant(13.0));
    CHECK(is_unmeasured(net, 1));
    CHECK(is_unmeasured(net, 3));
    for (std::size_t c = 0; c < 4; ++c) {
        CHECK(std::isnan(net.gap()[c]));
    }

    // A method's own array follows the same map; it must have one entry per previous contact.
    std::vector<double> wrong(3, 0.0);
    CHECK_THROWS_AS(net.carry(wrong, -1.0), std::invalid_argument);
    std::vector<double> warm{0.5, 1.5, 2.5, 3.5};
    net.carry(warm, -1.0);
    CHECK(warm == std::vector<double>{1.5, -1.0, 3.5, -1.0});
}

TEST_CASE("carry moves a method's array through growth and shrinkage", "[core][network]") {
    ContactNetwork<2> net(6, 0);
    net.update(std::vector<ContactKey>{key(0, 1), key(2, 3)});
    std::vector<double> p{1.0, 2.0};
    // grows: two new contacts in front and between
    net.update(std::vector<ContactKey>{key(0, 1), key(0, 5), key(1, 2), key(2, 3), key(4, 5)});
    net.carry(p, -1.0);
    CHECK(p == std::vector<double>{1.0, -1.0, -1.0, 2.0, -1.0});
    // shrinks: the front ones leave, the survivors move to the front
    p = {10.0, 11.0, 12.0, 13.0, 14.0};
    net.update(std::vector<ContactKey>{key(2, 3), key(4, 5)});
    net.carry(p, -1.0);
    CHECK(p == std::vector<double>{13.0, 14.0});
    // survivors move towards the back
    net.update(std::vector<ContactKey>{key(0, 1), key(0, 2), key(2, 3), key(3, 4), key(4, 5)});
    p = {20.0, 21.0};
    net.carry(p, 0.0);
    CHECK(p == std::vector<double>{0.0, 0.0, 20.0, 0.0, 21.0});
    // (0, 2) moves from 1 to 0, (3, 4) stays at 3, (4, 5) moves from 4 to 5
    p = {30.0, 31.0, 32.0, 33.0, 34.0};
    net.update(
        std::vector<ContactKey>{key(0, 2), key(1, 2), key(1, 3), key(3, 4), key(3, 5), key(4, 5)});
    net.carry(p, 0.0);
    CHECK(p == std::vector<double>{31.0, 0.0, 0.0, 33.0, 0.0, 34.0});
    // carried already: p has 6 entries, the previous list had 5
    CHECK_THROWS_AS(net.carry(p, 0.0), std::invalid_argument);
}

TEST_CASE("identity through random updates matches a map keyed by contact", "[core][network]") {
    // Reference model: std::map from key to the data written at the previous update. The
    // network must give every surviving contact its old data and every new one fresh data,
    // through lists that grow, shrink and shuffle, with periodic images and walls.
    constexpr std::uint32_t n = 9;
    constexpr std::uint32_t walls = 2;
    std::vector<ContactKey> universe;
    for (std::uint32_t i = 0; i < n; ++i) {
        for (std::uint32_t j = i + 1; j < n; ++j) {
            for (std::int32_t s = -1; s <= 1; ++s) {
                universe.push_back(key(i, j, {s, 0, 0}));
                universe.push_back(key(i, j, {s, 1, 0}));
            }
        }
        for (std::uint32_t w = 0; w < walls; ++w) {
            universe.push_back(key(i, n + w));
        }
    }
    std::sort(universe.begin(), universe.end());

    std::mt19937_64 rng(42);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    ContactNetwork<3> net(n, walls);
    struct Spring {
        double a;
        int b;
        bool operator==(const Spring&) const = default;
    };
    std::vector<Spring> springs; // a method's own array
    std::map<ContactKey, std::pair<double, Spring>> model;
    std::vector<bool> present(universe.size(), false);
    for (int step = 0; step < 60; ++step) {
        // Densities swing between sparse and dense lists so that sizes grow and shrink.
        const double p_keep = 0.3 + 0.6 * u(rng);
        const double p_new = 0.6 * u(rng);
        std::vector<ContactKey> keys;
        for (std::size_t q = 0; q < universe.size(); ++q) {
            present[q] = u(rng) < (present[q] ? p_keep : p_new);
            if (present[q]) {
                keys.push_back(universe[q]);
            }
        }
        const std::size_t before = net.size();
        const ContactTurnover t = net.update(keys);
        CHECK(t.kept + t.removed == before);
        CHECK(t.kept + t.created == keys.size());
        net.carry(springs, Spring{-1.0, -1});
        REQUIRE(springs.size() == keys.size());
        std::size_t kept = 0;
        for (std::size_t c = 0; c < keys.size(); ++c) {
            const auto it = model.find(keys[c]);
            if (it == model.end()) {
                CHECK(net.previous_index()[c] == ContactNetwork<3>::no_previous);
                CHECK(is_fresh(net, c));
                CHECK(springs[c] == Spring{-1.0, -1});
            } else {
                ++kept;
                CHECK(net.previous_index()[c] >= 0);
                CHECK(net.force()[c] == Vec<3>::Constant(it->second.first));
                CHECK(net.tangential_history()[c] == Vec<3>::Constant(-it->second.first));
                CHECK(springs[c] == it->second.second);
            }
        }
        CHECK(kept == t.kept);
        model.clear();
        for (std::size_t c = 0; c < keys.size(); ++c) {
            const double v = 100.0 * step + static_cast<double>(c);
            net.force()[c] = Vec<3>::Constant(v);
            net.tangential_history()[c] = Vec<3>::Constant(-v);
            springs[c] = Spring{v + 0.5, static_cast<int>(c)};
            model[keys[c]] = {v, springs[c]};
        }
    }
}

TEST_CASE("one pair through two periodic images is two contacts", "[core][network]") {
    ContactNetwork<2> net(2, 0);
    net.update(std::vector<ContactKey>{key(0, 1, {0, 0, 0}), key(0, 1, {1, 0, 0})});
    REQUIRE(net.size() == 2);
    net.force()[0] = Vec<2>(1.0, 0.0);
    net.force()[1] = Vec<2>(2.0, 0.0);
    // the image-0 contact opens, the image-1 one stays
    const ContactTurnover t = net.update(std::vector<ContactKey>{key(0, 1, {1, 0, 0})});
    CHECK(t.kept == 1);
    CHECK(t.removed == 1);
    CHECK(net.previous_index()[0] == 1);
    CHECK(net.force()[0] == Vec<2>(2.0, 0.0));
    // and the image −1 is a new contact again
    net.update(std::vector<ContactKey>{key(0, 1, {-1, 0, 0}), key(0, 1, {1, 0, 0})});
    CHECK(is_fresh(net, 0));
    CHECK(net.force()[1] == Vec<2>(2.0, 0.0));
}

TEST_CASE("a contact keeps its identity when one grain is wrapped", "[core][network]") {
    // Periodic x in [0, 10): grain 0 at x = 9.6 touches grain 1 at x = 0.3 through the boundary
    // (ℓ = x_1 + s L − x_0 = 0.7 for the raw shift s = 1). Grain 0 then moves past the upper face,
    // is wrapped to x = 0.1 (n_0 = 1) and the raw shift becomes 0; the key image
    // s' = s + n_0 − n_1 = 1 both times, so the contact survives with its history.
    Box<2> box;
    box.defined = true;
    box.lower = Vec<2>(0.0, 0.0);
    box.upper = Vec<2>(10.0, 10.0);
    box.periodic = {true, false};
    std::vector<Vec<2>> x{Vec<2>(9.6, 5.0), Vec<2>(0.3, 5.0)};
    std::vector<ImageCount<2>> n{ImageCount<2>::Zero(), ImageCount<2>::Zero()};
    const double L = 10.0;
    // Minimum-image raw shift of j seen from i along x.
    auto shift = [&](int i, int j) {
        return static_cast<std::int8_t>(-std::lround((x[j][0] - x[i][0]) / L));
    };
    const std::vector<WallPair> no_walls;
    std::vector<ContactKey> keys;
    ContactNetwork<2> net(2, 0);

    contact_keys_from_candidates<2>(std::vector<Pair>{{0, 1, {shift(0, 1), 0, 0}}}, no_walls,
                                    std::span<const ImageCount<2>>(n), 0, keys);
    REQUIRE(keys.size() == 1);
    CHECK(keys[0].image == std::array<std::int32_t, 3>{1, 0, 0});
    net.update(keys);
    net.tangential_history()[0] = Vec<2>(0.0, 0.25);
    const ImageCount<2> s_before = contact_shift<2>(net.keys()[0], n);
    CHECK(s_before == ImageCount<2>(1, 0));
    const Vec<2> l_before = x[1] + box.offset(s_before) - x[0];
    CHECK(l_before[0] == Approx(0.7).epsilon(1e-12));

    x[0][0] += 0.5;
    box.wrap(x[0], n[0]);
    REQUIRE(n[0] == ImageCount<2>(1, 0));
    CHECK(x[0][0] == Approx(0.1).epsilon(1e-12));
    CHECK(shift(0, 1) == 0);
    contact_keys_from_candidates<2>(std::vector<Pair>{{0, 1, {shift(0, 1), 0, 0}}}, no_walls,
                                    std::span<const ImageCount<2>>(n), 0, keys);
    CHECK(keys[0].image == std::array<std::int32_t, 3>{1, 0, 0});
    const ContactTurnover t = net.update(keys);
    CHECK(t.kept == 1);
    CHECK(net.tangential_history()[0] == Vec<2>(0.0, 0.25));
    // The inverse gives back the raw shift for the new image counters.
    const ImageCount<2> s_after = contact_shift<2>(net.keys()[0], n);
    CHECK(s_after == ImageCount<2>(0, 0));
    const Vec<2> l_after = x[1] + box.offset(s_after) - x[0];
    CHECK(l_after[0] == Approx(0.2).epsilon(1e-12));
}

TEST_CASE("contact_shift inverts wrap_invariant_image in 3D", "[core][network]") {
    std::mt19937 rng(7);
    std::uniform_int_distribution<int> d(-5, 5);
    std::vector<ImageCount<3>> n(5);
    for (auto& v : n) {
        v = ImageCount<3>(d(rng), d(rng), d(rng));
    }
    for (int trial = 0; trial < 50; ++trial) {
        const std::array<std::int8_t, 3> s{static_cast<std::int8_t>(d(rng)),
                                           static_cast<std::int8_t>(d(rng)),
                                           static_cast<std::int8_t>(d(rng))};
        const ContactKey k{1, 3, wrap_invariant_image<3>(s, n[1], n[3])};
        const ImageCount<3> back = contact_shift<3>(k, n);
        CHECK(back == ImageCount<3>(s[0], s[1], s[2]));
    }
    // Walls have no shift.
    CHECK(contact_shift<3>(ContactKey{1, 5, {}}, n) == ImageCount<3>::Zero());
}

TEST_CASE("keys from candidates: pairs and walls merged in key order", "[core][network]") {
    std::vector<ImageCount<2>> n(4, ImageCount<2>::Zero());
    n[2] = ImageCount<2>(1, 0); // grain 2 has been wrapped once along x
    const std::vector<Pair> pairs{
        {0, 1, {0, 0, 0}}, {0, 2, {-1, 0, 0}}, {0, 2, {0, 0, 0}}, {2, 3, {1, 0, 0}}};
    const std::vector<WallPair> walls{{0, 1}, {1, 0}, {3, 0}, {3, 1}};
    std::vector<ContactKey> keys;
    contact_keys_from_candidates<2>(pairs, walls, std::span<const ImageCount<2>>(n), 2, keys);
    const std::vector<ContactKey> expected{key(0, 1),
                                           key(0, 2, {-2, 0, 0}),
                                           key(0, 2, {-1, 0, 0}),
                                           key(0, 5),
                                           key(1, 4),
                                           key(2, 3, {2, 0, 0}),
                                           key(3, 4),
                                           key(3, 5)};
    CHECK(keys == expected);
    ContactNetwork<2> net(4, 2);
    CHECK_NOTHROW(net.update(keys));

    // A filter keeps a subset, still in order.
    contact_keys_from_candidates<2>(
        pairs, walls, std::span<const ImageCount<2>>(n), 2, keys,
        [](const Pair& p) { return p.j != 2; }, [](const WallPair& w) { return w.wall == 0; });
    CHECK(keys == std::vector<ContactKey>{key(0, 1), key(1, 4), key(2, 3, {2, 0, 0}), key(3, 4)});

    const std::vector<WallPair> none;
    auto build = [&](const std::vector<Pair>& p, const std::vector<WallPair>& w) {
        contact_keys_from_candidates<2>(p, w, std::span<const ImageCount<2>>(n), 2, keys);
    };
    CHECK_THROWS_AS(build({{1, 1, {1, 0, 0}}}, none), std::invalid_argument); // i == j
    CHECK_THROWS_AS(build({{2, 1, {0, 0, 0}}}, none), std::invalid_argument); // i > j
    CHECK_THROWS_AS(build({{0, 4, {0, 0, 0}}}, none), std::invalid_argument); // j out of range
    CHECK_THROWS_AS(build({{0, 1, {0, 0, 1}}}, none), std::invalid_argument); // shift past D
    CHECK_THROWS_AS(build({}, {{4, 0}}), std::invalid_argument);              // grain out of range
    CHECK_THROWS_AS(build({}, {{0, 2}}), std::invalid_argument);              // wall out of range
}

TEST_CASE("update rejects bad key lists and leaves the network unchanged", "[core][network]") {
    ContactNetwork<2> net(3, 1);
    const std::vector<ContactKey> good{key(0, 1), key(0, 1, {1, 0, 0}), key(1, 2), key(1, 3)};
    net.update(good);
    stamp(net, 1.0);
    auto rejects = [&](std::vector<ContactKey> keys) {
        CHECK_THROWS_AS(net.update(keys), std::invalid_argument);
        // unchanged: same list and data
        REQUIRE(net.size() == good.size());
        for (std::size_t c = 0; c < good.size(); ++c) {
            CHECK(net.keys()[c] == good[c]);
            CHECK(net.gap()[c] == -(1.0 + static_cast<double>(c)));
            CHECK(net.force()[c] == Vec<2>::Constant(2.0 * (1.0 + static_cast<double>(c))));
        }
    };
    rejects({key(1, 2), key(0, 1)});                       // unsorted pair
    rejects({key(0, 1, {1, 0, 0}), key(0, 1, {0, 0, 0})}); // unsorted image
    rejects({key(0, 1), key(0, 1)});                       // duplicate
    rejects({key(0, 1), key(1, 2), key(1, 2), key(1, 3)}); // duplicate inside
    rejects({key(3, 4)});                                  // i is a wall
    rejects({key(1, 1)});                                  // j == i
    rejects({key(2, 1)});                                  // j < i
    rejects({key(0, 4)});                                  // j past the last wall
    rejects({key(0, 3, {1, 0, 0})});                       // wall contact with an image
    rejects({key(0, 1, {0, 0, 1})});                       // image past D = 2
    try {
        net.update(std::vector<ContactKey>{key(0, 2), key(0, 1)});
    } catch (const std::invalid_argument& e) {
        CHECK_THAT(e.what(), Catch::Contains("keys[1]") && Catch::Contains("sorted"));
    }
    try {
        net.update(std::vector<ContactKey>{key(0, 2), key(0, 2)});
    } catch (const std::invalid_argument& e) {
        CHECK_THAT(e.what(), Catch::Contains("unique"));
    }
    CHECK_THROWS_AS(ContactNetwork<2>(std::numeric_limits<std::uint32_t>::max(), 1),
                    std::invalid_argument);
}

TEST_CASE("update with the network's own keys keeps every contact", "[core][network]") {
    ContactNetwork<2> net(4, 0);
    net.update(std::vector<ContactKey>{key(0, 1), key(1, 2), key(2, 3)});
    stamp(net, 5.0);
    const ContactTurnover t = net.update(net.keys());
    CHECK(t.kept == 3);
    CHECK(net.force()[2] == Vec<2>::Constant(14.0));
    // a suffix of its own keys: the front contact leaves
    const ContactTurnover t2 = net.update(net.keys().subspan(1));
    CHECK(t2.kept == 2);
    CHECK(t2.removed == 1);
    CHECK(net.keys()[0] == key(1, 2));
    CHECK(net.force()[0] == Vec<2>::Constant(12.0));
}

TEST_CASE("the Boost graph: edge c is contact c, built on demand", "[core][network]") {
    ContactNetwork<2> net(4, 2);
    const std::vector<ContactKey> keys{
        key(0, 1), key(0, 1, {1, 0, 0}), key(0, 3), key(0, 5), key(1, 2), key(2, 4), key(3, 4)};
    net.update(keys);
    CHECK_FALSE(net.graph_is_built());
    const ContactGraph& g = net.graph();
    CHECK(net.graph_is_built());
    CHECK(num_vertices(g) == 6);
    CHECK(num_edges(g) == keys.size());
    const auto index = get(boost::edge_index, g);
    for (const auto e : boost::make_iterator_range(edges(g))) {
        const std::size_t c = get(index, e);
        CHECK(source(e, g) == keys[c].i);
        CHECK(target(e, g) == keys[c].j);
    }
    // Vertex 0: out-edges are its contacts in ascending order; wall 4 (vertex 4) has in-edges.
    std::vector<std::size_t> out0;
    for (const auto e : boost::make_iterator_range(out_edges(0u, g))) {
        out0.push_back(get(index, e));
    }
    CHECK(out0 == std::vector<std::size_t>{0, 1, 2, 3});
    std::vector<std::size_t> in4;
    for (const auto e : boost::make_iterator_range(in_edges(4u, g))) {
        in4.push_back(get(index, e));
    }
    CHECK(in4 == std::vector<std::size_t>{5, 6});
    CHECK(in_degree(1u, g) == 2); // both images of (0, 1)
    // An update invalidates it; the next call rebuilds it for the new list.
    net.update(std::vector<ContactKey>{key(1, 2)});
    CHECK_FALSE(net.graph_is_built());
    CHECK(num_edges(net.graph()) == 1);
}

TEST_CASE("updates are deterministic: the same sequence gives the same bytes", "[core][network]") {
    auto run = [](ContactNetwork<3>& net, std::vector<double>& own) {
        std::mt19937 rng(3);
        std::uniform_int_distribution<std::uint32_t> pick(0, 19);
        for (int step = 0; step < 20; ++step) {
            std::vector<ContactKey> keys;
            for (std::uint32_t i = 0; i < 20; ++i) {
                const std::uint32_t j = pick(rng);
                if (j > i) {
                    keys.push_back(key(i, j));
                }
            }
            std::sort(keys.begin(), keys.end());
            keys.erase(std::unique(keys.begin(), keys.end()), keys.end());
            net.update(keys);
            net.carry(own, 0.0);
            for (std::size_t c = 0; c < net.size(); ++c) {
                if (net.previous_index()[c] < 0) {
                    net.force()[c] = Vec<3>::Constant(std::sqrt(static_cast<double>(step + c)));
                    own[c] = 1.0 / (1.0 + static_cast<double>(c));
                }
            }
        }
    };
    ContactNetwork<3> a(20, 0);
    ContactNetwork<3> b(20, 0);
    std::vector<double> own_a;
    std::vector<double> own_b;
    run(a, own_a);
    run(b, own_b);
    REQUIRE(a.size() == b.size());
    CHECK(std::memcmp(a.force().data(), b.force().data(), a.size() * sizeof(Vec<3>)) == 0);
    CHECK(std::memcmp(own_a.data(), own_b.data(), own_a.size() * sizeof(double)) == 0);
    CHECK(std::equal(a.keys().begin(), a.keys().end(), b.keys().begin()));
}

TEST_CASE("updates reuse the buffers once they have grown", "[core][network]") {
    // The buffers are not reallocated by lists no longer than the longest seen: the data
    // pointers stay put (a reallocation would move them).
    ContactNetwork<2> net(50, 1);
    std::vector<ContactKey> full;
    for (std::uint32_t i = 0; i < 49; ++i) {
        full.push_back(key(i, i + 1));
        full.push_back(key(i, 50));
    }
    net.update(full);
    const std::int32_t* previous_a = net.previous_index().data();
    net.update(full); // previous_index() alternates between two buffers: both grow now
    const std::int32_t* previous_b = net.previous_index().data();
    std::vector<double> own(full.size(), 0.0);
    const auto* keys = net.keys().data();
    const auto* force = net.force().data();
    const auto* normal = net.normal().data();
    const double* own_data = own.data();
    std::mt19937 rng(1);
    for (int step = 0; step < 10; ++step) {
        std::vector<ContactKey> some;
        for (const ContactKey& k : full) {
            if (rng() % 3 != 0) {
                some.push_back(k);
            }
        }
        net.update(some);
        net.carry(own, 0.0);
        CHECK(net.keys().data() == keys);
        CHECK(net.force().data() == force);
        CHECK(net.normal().data() == normal);
        CHECK(own.data() == own_data);
        const std::int32_t* previous = net.previous_index().data();
        CHECK((previous == previous_a || previous == previous_b));
    }
}
