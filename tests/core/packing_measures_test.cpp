#include "core/packing_measures.hpp"
#include "tests/support/contact_keys.hpp"

#include <catch2/catch.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <random>
#include <stdexcept>
#include <vector>

using namespace grains;

using grains::test::key;

namespace {

// A periodic L × L triangular lattice in oblique coordinates (a, b): site a + L b touches its
// six neighbours (±1, 0), (0, ±1), ±(−1, 1). Each of the 3 L² bonds is one key, with the image of
// the wrap it crosses. Every grain has exactly 6 contacts.
std::vector<ContactKey> triangular_lattice(int L) {
    std::vector<ContactKey> keys;
    const std::array<std::array<int, 2>, 3> bonds{{{1, 0}, {0, 1}, {-1, 1}}};
    for (int b = 0; b < L; ++b) {
        for (int a = 0; a < L; ++a) {
            for (const auto& d : bonds) {
                const int a2 = a + d[0];
                const int b2 = b + d[1];
                const int wa = a2 < 0 ? -1 : (a2 >= L ? 1 : 0);
                const int wb = b2 >= L ? 1 : 0;
                auto p = static_cast<std::uint32_t>(a + L * b);
                auto q = static_cast<std::uint32_t>((a2 - wa * L) + L * (b2 - wb * L));
                std::array<std::int32_t, 3> image{wa, wb, 0};
                if (p > q) {
                    std::swap(p, q);
                    image = {-wa, -wb, 0};
                }
                keys.push_back(key(p, q, image));
            }
        }
    }
    std::sort(keys.begin(), keys.end());
    return keys;
}

// Appends keys and re-sorts.
std::vector<ContactKey> with(std::vector<ContactKey> keys, const std::vector<ContactKey>& extra) {
    keys.insert(keys.end(), extra.begin(), extra.end());
    std::sort(keys.begin(), keys.end());
    return keys;
}

std::vector<std::uint8_t> all_bearing(std::size_t m) {
    return std::vector<std::uint8_t>(m, 1);
}

// Reference: sweep until nothing changes, recounting every grain's contacts each sweep.
std::vector<std::uint8_t> rattlers_by_sweeps(std::span<const ContactKey> keys,
                                             std::span<const std::uint8_t> mask, std::size_t n,
                                             std::uint32_t k) {
    std::vector<std::uint8_t> kept(n, 1);
    for (bool changed = true; changed;) {
        changed = false;
        std::vector<std::uint32_t> count(n, 0);
        for (std::size_t c = 0; c < keys.size(); ++c) {
            if (mask[c] == 0 || kept[keys[c].i] == 0) {
                continue;
            }
            if (keys[c].j >= n) {
                ++count[keys[c].i];
            } else if (kept[keys[c].j] != 0) {
                ++count[keys[c].i];
                ++count[keys[c].j];
            }
        }
        for (std::size_t g = 0; g < n; ++g) {
            if (kept[g] != 0 && count[g] < k) {
                kept[g] = 0;
                changed = true;
            }
        }
    }
    return kept;
}

} // namespace

TEST_CASE("default k: D + 1 without friction, 2 with", "[core][rattlers]") {
    CHECK(default_min_contacts(2, 0.0) == 3);
    CHECK(default_min_contacts(3, 0.0) == 4);
    CHECK(default_min_contacts(2, 0.3) == 2);
    CHECK(default_min_contacts(3, 0.5) == 2);
}

TEST_CASE("frictionless triangular lattice: a grain with one contact is a rattler",
          "[core][rattlers]") {
    // 16 lattice grains with 6 contacts each and grain 16 touching grain 0 only.
    const std::vector<ContactKey> keys = with(triangular_lattice(4), {key(0, 16)});
    REQUIRE(keys.size() == 49);
    ContactNetwork<2> net(17, 0);
    net.update(keys);
    RattlerAnalysis r;
    remove_rattlers(net, all_bearing(net.size()), default_min_contacts(2, 0.0), r);
    CHECK(r.min_contacts == 3);
    CHECK(r.non_rattler_count == 16);
    CHECK(r.rattler_count() == 1);
    CHECK(r.non_rattler[16] == 0);
    CHECK(std::count(r.non_rattler.begin(), r.non_rattler.end(), 1) == 16);
    CHECK(r.rattler_fraction() == Approx(1.0 / 17.0).epsilon(1e-15));
    // z* = 2 · 48 / 16 = 6 exactly: the lattice, not (2 · 49) / 17
    CHECK(r.grain_grain_contacts == 48);
    CHECK(r.grain_wall_contacts == 0);
    CHECK(r.coordination() == 6.0);
    CHECK(r.grain_coordination() == 6.0);
    CHECK(r.contact_count[0] == 6); // grain 0 lost its contact with the rattler
    CHECK(r.contact_count[16] == 0);
}

TEST_CASE("removing one rattler can make another: the cascade", "[core][rattlers]") {
    // Grain 16 touches lattice grains 0, 1 and grain 17; grain 17 touches 16 only. With k = 3,
    // 17 goes first (1 contact), which leaves 16 with 2: it goes too.
    const std::vector<ContactKey> lattice = triangular_lattice(4);
    ContactNetwork<2> net(18, 0);
    net.update(with(lattice, {key(0, 16), key(1, 16), key(16, 17)}));
    RattlerAnalysis r;
    remove_rattlers(net, all_bearing(net.size()), 3, r);
    CHECK(r.non_rattler[16] == 0);
    CHECK(r.non_rattler[17] == 0);
    CHECK(r.non_rattler_count == 16);
    CHECK(r.coordination() == 6.0);

    // Without the cascade: 17 also touches lattice grains 2 and 3, so it has 3 contacts and
    // 16 keeps 3 (0, 1, 17). All 18 stay: N_gg = 48 + 5, z* = 2 · 53 / 18.
    net.update(with(lattice, {key(0, 16), key(1, 16), key(2, 17), key(3, 17), key(16, 17)}));
    remove_rattlers(net, all_bearing(net.size()), 3, r);
    CHECK(r.non_rattler_count == 18);
    CHECK(r.grain_grain_contacts == 53);
    CHECK(r.coordination() == Approx(106.0 / 18.0).epsilon(1e-15));
    CHECK(r.contact_count[16] == 3);
    CHECK(r.contact_count[0] == 7);

    // With k = 4 the whole lattice survives (6 ≥ 4) but both extra grains go.
    remove_rattlers(net, all_bearing(net.size()), 4, r);
    CHECK(r.non_rattler_count == 16);
    // With k = 7 nothing survives: every grain has at most 7 and removal cascades.
    remove_rattlers(net, all_bearing(net.size()), 7, r);
    CHECK(r.non_rattler_count == 0);
    CHECK(r.rattler_fraction() == 1.0);
    CHECK(r.coordination() == 0.0);
}

TEST_CASE("frictional k = 2: walls count and are never removed", "[core][rattlers]") {
    // Grain 0 between walls 5 and 6 (bodies): 2 contacts, kept with k = 2.
    // Grains 1-2-3: 1 on wall 5, 1–2, 2–3; 3 has one contact and the chain unzips to the wall.
    // Grain 4 alone: a rattler.
    ContactNetwork<3> net(5, 2);
    net.update(std::vector<ContactKey>{key(0, 5), key(0, 6), key(1, 2), key(1, 5), key(2, 3)});
    RattlerAnalysis r;
    remove_rattlers(net, all_bearing(net.size()), default_min_contacts(3, 0.4), r);
    CHECK(r.non_rattler == std::vector<std::uint8_t>{1, 0, 0, 0, 0});
    CHECK(r.grain_grain_contacts == 0);
    CHECK(r.grain_wall_contacts == 2);
    // z* = (2 · 0 + 2) / 1; the grain–grain part is 0
    CHECK(r.coordination() == 2.0);
    CHECK(r.grain_coordination() == 0.0);
    CHECK(r.rattler_fraction() == Approx(0.8).epsilon(1e-15));
    // The same network with k = D + 1 = 4 keeps nothing.
    remove_rattlers(net, all_bearing(net.size()), 4, r);
    CHECK(r.non_rattler_count == 0);
}

TEST_CASE("z* with grain–wall contacts, by hand", "[core][rattlers]") {
    // A triangle 0-1-2 of grains, each on wall 4 (body 4); grain 3 touches grain 2 only.
    // k = 3: 3 goes, 0, 1, 2 keep 3 contacts each (2 grains + the wall).
    // N_nr = 3, N_gg = 3, N_gw = 3: z* = (2·3 + 3)/3 = 3, z*_gg = 2·3/3 = 2.
    ContactNetwork<2> net(4, 1);
    net.update(std::vector<ContactKey>{key(0, 1), key(0, 2), key(0, 4), key(1, 2), key(1, 4),
                                       key(2, 3), key(2, 4)});
    RattlerAnalysis r;
    remove_rattlers(net, all_bearing(net.size()), 3, r);
    CHECK(r.non_rattler == std::vector<std::uint8_t>{1, 1, 1, 0});
    CHECK(r.grain_grain_contacts == 3);
    CHECK(r.grain_wall_contacts == 3);
    CHECK(r.coordination() == 3.0);
    CHECK(r.grain_coordination() == 2.0);
    CHECK(r.rattler_fraction() == 0.25);
    CHECK(r.contact_count == std::vector<std::uint32_t>{3, 3, 3, 0});
}

TEST_CASE("force-bearing contacts from the normal force", "[core][rattlers]") {
    // A triangle 0-1-2 on wall 3 (body 3). Contact (0, 1) has only a tangential force and (1, 3)
    // a normal force below the threshold; (2, 3) is attractive (cohesive), which bears force.
    // With k = 3, grain 0 (2 bearing contacts) and grain 1 (1) go, leaving grain 2 with 2.
    ContactNetwork<2> net(3, 1);
    net.update(
        std::vector<ContactKey>{key(0, 1), key(0, 2), key(0, 3), key(1, 2), key(1, 3), key(2, 3)});
    for (std::size_t c = 0; c < net.size(); ++c) {
        net.normal()[c] = Vec<2>(0.0, 1.0);
        net.force()[c] = Vec<2>(0.3, 2.0);
    }
    net.force()[0] = Vec<2>(5.0, 0.0);  // tangential only
    net.force()[4] = Vec<2>(1.0, 1e-9); // F_N below the threshold
    net.force()[5] = Vec<2>(0.0, -3.0); // attractive
    std::vector<std::uint8_t> mask;
    force_bearing_mask(net, 1e-6, mask);
    CHECK(mask == std::vector<std::uint8_t>{0, 1, 1, 1, 0, 1});
    RattlerAnalysis r;
    remove_rattlers(net, mask, 3, r);
    CHECK(r.non_rattler_count == 0);
    // With k = 2, grain 1 (one bearing contact, with 2) goes; 0 and 2 keep 2 each.
    remove_rattlers(net, mask, 2, r);
    CHECK(r.non_rattler == std::vector<std::uint8_t>{1, 0, 1});
    CHECK(r.grain_grain_contacts == 1);
    CHECK(r.grain_wall_contacts == 2);
    CHECK(r.coordination() == 2.0);

    CHECK_THROWS_AS(force_bearing_mask(net, -1.0, mask), std::invalid_argument);
    CHECK_THROWS_AS(force_bearing_mask(net, std::numeric_limits<double>::quiet_NaN(), mask),
                    std::invalid_argument);
    CHECK_THROWS_AS(remove_rattlers(net, mask, 0, r), std::invalid_argument);
    const std::vector<std::uint8_t> short_mask(2, 1);
    CHECK_THROWS_AS(remove_rattlers(net, short_mask, 2, r), std::invalid_argument);
}

TEST_CASE("rattler removal agrees with repeated sweeps on random networks", "[core][rattlers]") {
    // The queue algorithm visits each contact at most twice; the reference recounts everything
    // until nothing changes. Both must find the same unique largest set, for k = 1 … 5, and the
    // reused output buffers must not leak one call into the next.
    std::mt19937 rng(5);
    RattlerAnalysis r;
    for (int trial = 0; trial < 30; ++trial) {
        const std::uint32_t n = 40 + 5 * static_cast<std::uint32_t>(trial);
        const std::uint32_t walls = 2;
        std::uniform_int_distribution<std::uint32_t> body(0, n + walls - 1);
        std::vector<ContactKey> keys;
        for (std::uint32_t q = 0; q < 2 * n; ++q) {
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
            x = rng() % 5 != 0 ? 1 : 0;
        }
        ContactNetwork<3> net(n, walls);
        net.update(keys);
        for (int k = 1; k <= 5; ++k) {
            remove_rattlers(net, mask, k, r);
            const auto expected = rattlers_by_sweeps(keys, mask, n, static_cast<std::uint32_t>(k));
            CHECK(r.non_rattler == expected);
            CHECK(r.non_rattler_count ==
                  static_cast<std::size_t>(std::count(expected.begin(), expected.end(), 1)));
            for (std::uint32_t g = 0; g < n; ++g) {
                if (r.non_rattler[g] != 0) {
                    CHECK(r.contact_count[g] >= static_cast<std::uint32_t>(k));
                }
            }
            // Σ per-grain counts = 2 N_gg + N_gw
            std::size_t total = 0;
            for (const std::uint32_t x : r.contact_count) {
                total += x;
            }
            CHECK(total == 2 * r.grain_grain_contacts + r.grain_wall_contacts);
        }
    }
}
