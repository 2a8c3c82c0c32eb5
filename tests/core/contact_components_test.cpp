#include "core/contact_components.hpp"
#include "tests/support/contact_keys.hpp"

#include <catch2/catch.hpp>

#include <boost/graph/adjacency_list.hpp>
#include <boost/graph/connected_components.hpp>

#include <algorithm>
#include <random>
#include <stdexcept>
#include <vector>

using namespace grains;

using grains::test::key;

namespace {

std::vector<std::uint32_t> listing(std::span<const std::uint32_t> s) {
    return std::vector<std::uint32_t>(s.begin(), s.end());
}

} // namespace

TEST_CASE("components of chains, pairs and isolated grains", "[core][components]") {
    // 0-1-2-3 a chain, 4 alone, 5-6 a pair
    const std::vector<ContactKey> keys{key(0, 1), key(1, 2), key(2, 3), key(5, 6)};
    ContactComponents cc;
    find_components(keys, 7, cc);
    REQUIRE(cc.count() == 3);
    CHECK(cc.grain_component == std::vector<std::uint32_t>{0, 0, 0, 0, 1, 2, 2});
    CHECK(cc.contact_component == std::vector<std::int32_t>{0, 0, 0, 2});
    CHECK(listing(cc.contacts_of(0)) == std::vector<std::uint32_t>{0, 1, 2});
    CHECK(cc.contacts_of(1).empty());
    CHECK(listing(cc.contacts_of(2)) == std::vector<std::uint32_t>{3});
    CHECK(listing(cc.grains_of(0)) == std::vector<std::uint32_t>{0, 1, 2, 3});
    CHECK(listing(cc.grains_of(1)) == std::vector<std::uint32_t>{4});
    CHECK(listing(cc.grains_of(2)) == std::vector<std::uint32_t>{5, 6});
}

TEST_CASE("two clusters on the same wall stay separate", "[core][components]") {
    // Grains 0, 1 touch each other and wall 0 (body 4); grains 2, 3 likewise. A wall has infinite
    // mass: the two clusters are independent sub-problems. Grain 1 also touches wall 1 (body 5).
    ContactNetwork<2> net(4, 2);
    net.update(std::vector<ContactKey>{key(0, 1), key(0, 4), key(1, 4), key(1, 5), key(2, 3),
                                       key(2, 4), key(3, 4)});
    ContactComponents cc;
    find_components(net, cc);
    REQUIRE(cc.count() == 2);
    CHECK(cc.grain_component == std::vector<std::uint32_t>{0, 0, 1, 1});
    // wall contacts belong to their grain's component
    CHECK(cc.contact_component == std::vector<std::int32_t>{0, 0, 0, 0, 1, 1, 1});
    CHECK(listing(cc.contacts_of(0)) == std::vector<std::uint32_t>{0, 1, 2, 3});
    CHECK(listing(cc.contacts_of(1)) == std::vector<std::uint32_t>{4, 5, 6});
    // The graph is not needed for components.
    CHECK_FALSE(net.graph_is_built());
}

TEST_CASE("a moving wall or body joins its contacts, an imposed one does not",
          "[core][components]") {
    // Grains 0 … 7, walls 0 (key 8) and 1 (key 9). Grains 0, 1 are body 0, grains 2, 3 body 1.
    // Grain 4 touches grain 0, grain 5 touches grain 1 (key (1, 5)) and grain 3 is key (3, 6)'s
    // first grain; grains 6, 7 each touch wall 1.
    const std::vector<ContactKey> keys{key(0, 4), key(1, 5), key(3, 6), key(6, 9), key(7, 9)};
    const std::vector<std::int32_t> grain_body{0, 0, 1, 1, -1, -1, -1, -1};
    ContactComponents cc;
    SECTION("body 0 and wall 1 move, body 1 is imposed") {
        const std::vector<std::uint8_t> bodies{1, 0}, walls{0, 1};
        find_components(keys, 8, cc, {}, {grain_body, bodies, walls});
        // {0, 1, 4, 5} through body 0; {2}, {3} alone; {6, 7} through wall 1.
        CHECK(cc.grain_component == std::vector<std::uint32_t>{0, 0, 1, 2, 0, 0, 3, 3});
        // (3, 6) belongs to grain 6's component: grain 3 is no node.
        CHECK(cc.contact_component == std::vector<std::int32_t>{0, 0, 3, 3, 3});
    }
    SECTION("no coupling: walls and bodies join nothing but grains") {
        find_components(keys, 8, cc);
        CHECK(cc.grain_component == std::vector<std::uint32_t>{0, 1, 2, 3, 0, 1, 3, 4});
    }
}

TEST_CASE("components are numbered by their smallest grain", "[core][components]") {
    // {1, 4} is found first in contact order, but {0, 3} holds grain 0: it is component 0.
    const std::vector<ContactKey> keys{key(0, 3), key(1, 4)};
    std::vector<ContactKey> reordered{key(1, 4)};
    ContactComponents cc;
    find_components(keys, 5, cc);
    CHECK(cc.grain_component == std::vector<std::uint32_t>{0, 1, 2, 0, 1});
    CHECK(cc.contact_component == std::vector<std::int32_t>{0, 1});
    // Grain 2 alone is component 2; with contact (0, 3) gone, 3 becomes its own component 3.
    find_components(reordered, 5, cc);
    CHECK(cc.grain_component == std::vector<std::uint32_t>{0, 1, 2, 3, 1});
    CHECK(cc.count() == 4);
}

TEST_CASE("a mask keeps only some contacts", "[core][components]") {
    // Chain 0-1-2 plus wall contacts; the contact (1, 2) is inactive.
    const std::vector<ContactKey> keys{key(0, 1), key(1, 2), key(1, 3), key(2, 3)};
    const std::vector<std::uint8_t> mask{1, 0, 1, 0};
    ContactComponents cc;
    find_components(keys, 3, cc, mask);
    REQUIRE(cc.count() == 2);
    CHECK(cc.grain_component == std::vector<std::uint32_t>{0, 0, 1});
    CHECK(cc.contact_component == std::vector<std::int32_t>{0, ContactComponents::outside_mask, 0,
                                                            ContactComponents::outside_mask});
    CHECK(listing(cc.contacts_of(0)) == std::vector<std::uint32_t>{0, 2});
    CHECK(cc.contacts_of(1).empty());
    CHECK(cc.contacts.size() == 2);
    const std::vector<std::uint8_t> short_mask{1, 1};
    CHECK_THROWS_AS(find_components(keys, 3, cc, short_mask), std::invalid_argument);
}

TEST_CASE("both periodic images of a pair are in the same component", "[core][components]") {
    const std::vector<ContactKey> keys{key(0, 1), key(0, 1, {1, 0, 0}), key(2, 3, {0, -1, 0})};
    ContactComponents cc;
    find_components(keys, 4, cc);
    CHECK(cc.grain_component == std::vector<std::uint32_t>{0, 0, 1, 1});
    CHECK(listing(cc.contacts_of(0)) == std::vector<std::uint32_t>{0, 1});
}

TEST_CASE("components agree with boost::connected_components", "[core][components]") {
    // Random sparse networks with walls and a random mask; the reference is Boost's DFS on an
    // undirected adjacency_list of the masked grain–grain contacts. Boost numbers components in
    // the order it meets their first vertex, which is also the order of their smallest grain,
    // so the labels must be equal, not only the partitions.
    std::mt19937 rng(11);
    ContactComponents cc;
    for (int trial = 0; trial < 20; ++trial) {
        const std::uint32_t n = 50 + 10 * static_cast<std::uint32_t>(trial);
        const std::uint32_t walls = 3;
        std::uniform_int_distribution<std::uint32_t> body(0, n + walls - 1);
        std::vector<ContactKey> keys;
        for (std::uint32_t q = 0; q < n; ++q) {
            const std::uint32_t a = body(rng) % n;
            const std::uint32_t b = body(rng);
            if (a != b) {
                keys.push_back(b < n ? key(std::min(a, b), std::max(a, b)) : key(a, b));
            }
        }
        std::sort(keys.begin(), keys.end());
        keys.erase(std::unique(keys.begin(), keys.end()), keys.end());
        std::vector<std::uint8_t> mask(keys.size());
        for (auto& x : mask) {
            x = rng() % 4 != 0 ? 1 : 0;
        }
        find_components(keys, n, cc, mask);

        boost::adjacency_list<boost::vecS, boost::vecS, boost::undirectedS> g(n);
        for (std::size_t c = 0; c < keys.size(); ++c) {
            if (keys[c].j < n && mask[c] != 0) {
                add_edge(keys[c].i, keys[c].j, g);
            }
        }
        std::vector<int> label(n);
        const int count = boost::connected_components(g, label.data());
        REQUIRE(cc.count() == static_cast<std::size_t>(count));
        for (std::uint32_t v = 0; v < n; ++v) {
            CHECK(cc.grain_component[v] == static_cast<std::uint32_t>(label[v]));
        }
        // every masked contact is listed once, in its grain's component, in ascending order
        std::size_t listed = 0;
        for (std::size_t k = 0; k < cc.count(); ++k) {
            const auto list = cc.contacts_of(k);
            CHECK(std::is_sorted(list.begin(), list.end()));
            for (const std::uint32_t c : list) {
                CHECK(cc.grain_component[keys[c].i] == k);
            }
            listed += list.size();
        }
        CHECK(listed == static_cast<std::size_t>(std::count(mask.begin(), mask.end(), 1)));
    }
}
