// The event heap against an ordered set of (time, grain) under random updates.
#include "solvers/ed/ed_event_heap.hpp"

#include <catch2/catch.hpp>

#include <cstdint>
#include <limits>
#include <random>
#include <set>
#include <utility>
#include <vector>

using namespace grains::ed;

TEST_CASE("the event heap orders grains by (time, grain) under any update",
          "[solvers][ed][calendar]") {
    for (std::size_t n : {1u, 2u, 5u, 17u, 1000u}) {
        EventHeap heap;
        heap.reset(n);
        std::vector<double> key(n, std::numeric_limits<double>::infinity());
        std::set<std::pair<double, std::uint32_t>> reference;
        for (std::uint32_t i = 0; i < n; ++i) {
            reference.insert({key[i], i});
        }
        std::mt19937_64 rng(n);
        std::uniform_int_distribution<std::uint32_t> pick(0, static_cast<std::uint32_t>(n - 1));
        std::uniform_int_distribution<int> coarse(0, 20); // many equal times: ties by grain
        double now = 0.0;
        for (int step = 0; step < 20000; ++step) {
            // As in ed: mostly the top grain gets a later time, sometimes any grain any time.
            const std::uint32_t i = step % 3 ? heap.top().grain : pick(rng);
            const double t =
                step % 11 == 0 ? std::numeric_limits<double>::infinity() : now + coarse(rng) * 0.25;
            reference.erase({key[i], i});
            key[i] = t;
            reference.insert({t, i});
            heap.set(i, t);
            REQUIRE(heap.top().grain == reference.begin()->second);
            REQUIRE(heap.top().time == reference.begin()->first);
            REQUIRE(heap.time_of(i) == t);
            if (std::isfinite(heap.top().time)) {
                now = heap.top().time;
            }
        }
    }
}
