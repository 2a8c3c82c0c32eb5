// ed's two event calendars (the 4-ary heap and the calendar queue) against an ordered set of
// (time, grain), under the updates ed makes and under changes of the event rate.
#include "solvers/ed/ed_event_calendar.hpp"
#include "solvers/ed/ed_event_heap.hpp"

#include <catch2/catch.hpp>

#include <cmath>
#include <cstdint>
#include <limits>
#include <random>
#include <set>
#include <utility>
#include <vector>

using namespace grains::ed;

TEMPLATE_TEST_CASE("event calendars order grains by (time, grain) under any update",
                   "[solvers][ed][calendar]", EventHeap, EventCalendar) {
    for (std::size_t n : {1u, 2u, 5u, 17u, 1000u}) {
        TestType calendar;
        calendar.reset(n);
        std::vector<double> key(n, std::numeric_limits<double>::infinity());
        std::set<std::pair<double, std::uint32_t>> reference;
        for (std::uint32_t i = 0; i < n; ++i) {
            reference.insert({key[i], i});
        }
        std::mt19937_64 rng(n);
        std::uniform_int_distribution<std::uint32_t> pick(0, static_cast<std::uint32_t>(n - 1));
        std::uniform_int_distribution<int> coarse(0, 20); // many equal times: ties by grain
        std::exponential_distribution<double> wait(1.0);
        double now = 0.0;
        for (int step = 0; step < 40000; ++step) {
            // As in ed: mostly the top grain gets a later time, sometimes any grain any later
            // time, sometimes +∞; the rate of events changes by 10⁴ halfway (a cooling gas).
            const double scale = step < 20000 ? 1.0 : 1e4;
            const std::uint32_t i = step % 3 ? calendar.top().grain : pick(rng);
            double t = now + scale * (step % 2 ? coarse(rng) * 0.25 : wait(rng));
            if (step % 11 == 0) {
                t = std::numeric_limits<double>::infinity();
            } else if (step % 97 == 0) {
                t = now + 1e3 * scale * wait(rng); // far beyond the ring: the overflow list
            }
            reference.erase({key[i], i});
            key[i] = t;
            reference.insert({t, i});
            calendar.set(i, t);
            REQUIRE(calendar.top().grain == reference.begin()->second);
            REQUIRE(calendar.top().time == reference.begin()->first);
            REQUIRE(calendar.time_of(i) == t);
            if (std::isfinite(calendar.top().time)) {
                now = calendar.top().time;
            }
        }
    }
}
