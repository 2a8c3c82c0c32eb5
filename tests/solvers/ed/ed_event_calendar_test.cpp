// ed's two event calendars (the 4-ary heap and the calendar queue) against an ordered set of
// (time, grain), under the updates ed makes and under changes of the event rate, and under the
// relabelling of grains that the engine's renumbering makes.
#include "solvers/ed/ed_event_calendar.hpp"
#include "solvers/ed/ed_event_heap.hpp"

#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numeric>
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

TEMPLATE_TEST_CASE("relabelled grains keep their times and their rank as tie-break",
                   "[solvers][ed][calendar][renumber]", EventHeap, EventCalendar) {
    // The engine renumbers its grains (ed_renumber.cpp): after relabel(new_of_old) grain
    // new_of_old[g] holds g's time and its ties are still broken by g, the scene's index.
    const std::size_t n = 300;
    TestType calendar;
    calendar.reset(n);
    std::vector<double> key(n, std::numeric_limits<double>::infinity());
    std::set<std::pair<double, std::uint32_t>> reference; // (time, rank)
    std::vector<std::uint32_t> grain_of_rank(n), rank_of_grain(n);
    for (std::uint32_t i = 0; i < n; ++i) {
        reference.insert({key[i], i});
        grain_of_rank[i] = rank_of_grain[i] = i;
    }
    std::mt19937_64 rng(3);
    std::uniform_int_distribution<int> coarse(0, 8); // many equal times
    double now = 0.0;
    for (int step = 0; step < 20000; ++step) {
        if (step % 1000 == 999) {
            std::vector<std::uint32_t> new_of_old(n);
            std::iota(new_of_old.begin(), new_of_old.end(), 0u);
            std::shuffle(new_of_old.begin(), new_of_old.end(), rng);
            calendar.relabel(new_of_old);
            for (std::uint32_t r = 0; r < n; ++r) {
                grain_of_rank[r] = new_of_old[grain_of_rank[r]];
                rank_of_grain[grain_of_rank[r]] = r;
            }
        }
        const std::uint32_t i = calendar.top().grain;
        const std::uint32_t r = rank_of_grain[i];
        const double t = now + 0.5 * coarse(rng);
        reference.erase({key[r], r});
        key[r] = t;
        reference.insert({t, r});
        calendar.set(i, t);
        REQUIRE(calendar.top().time == reference.begin()->first);
        REQUIRE(calendar.top().grain == grain_of_rank[reference.begin()->second]);
        REQUIRE(calendar.top().rank == reference.begin()->second);
        REQUIRE(calendar.time_of(i) == t);
        now = calendar.top().time;
    }
}
