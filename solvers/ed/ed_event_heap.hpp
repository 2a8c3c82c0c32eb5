#pragma once
// One of ed's event calendars: an indexed 4-ary min-heap holding one event time per grain.
//
// ed schedules a single event per grain (its earliest predicted event, Smallenburg 2022), so the
// calendar is a priority queue over grains whose keys change: `set(i, t)` moves grain i's entry
// up or down, O(log₄ n); `top()` is the earliest. Keys are (time, rank), compared
// lexicographically, the rank of a grain being its index in the scene: no two keys are equal, so
// the order in which events come out depends only on the keys, never on the history of the heap
// (determinism, ties broken by scene index). The engine renumbers its grains from time to time
// (ed_renumber.cpp); `relabel` then renames the grains of the entries and keeps their ranks, so
// that the order of events is the same whatever the engine's numbering.
//
// Four children per node, 16-byte entries, and the root stored in slot 3 of a 64-byte aligned
// array: the four children of a node fill exactly one cache line, and the heap is half as deep as
// a binary one. docs/theory/ed.md ("Event calendar") compares it
// with the binary heap and with the calendar queue (ed_event_calendar.hpp) on ed's own events.
#include "solvers/ed/ed_aligned.hpp"

#include <cstdint>
#include <limits>
#include <vector>

namespace grains::ed {

class EventHeap {
  public:
    struct Entry {
        double time;
        std::uint32_t grain; // the engine's index
        std::uint32_t rank;  // the scene's index: the tie-break
    };
    static_assert(sizeof(Entry) == 16, "four children per cache line");

    // n grains, every one at time +∞.
    void reset(std::size_t n) {
        n_ = n;
        heap_.assign(n + offset, Entry{std::numeric_limits<double>::infinity(), 0, 0});
        where_.resize(n);
        for (std::size_t k = 0; k < n; ++k) {
            const auto grain = static_cast<std::uint32_t>(k);
            place(k, {std::numeric_limits<double>::infinity(), grain, grain});
        }
    }

    // Grain g becomes grain new_of_old[g], keeping its time and rank: O(n), the heap's order
    // untouched (the keys do not change).
    void relabel(const std::vector<std::uint32_t>& new_of_old) {
        std::vector<std::uint32_t> where(n_);
        for (std::size_t k = 0; k < n_; ++k) {
            Entry& e = heap_[k + offset];
            e.grain = new_of_old[e.grain];
            where[e.grain] = static_cast<std::uint32_t>(k);
        }
        where_.swap(where);
    }

    bool empty() const { return n_ == 0; }
    const Entry& top() const { return heap_[offset]; }
    double time_of(std::uint32_t grain) const { return at(where_[grain]).time; }

    // Gives grain i the event time t (any time: earlier or later than its previous one).
    void set(std::uint32_t grain, double time) {
        std::size_t k = where_[grain];
        const Entry e{time, grain, at(k).rank};
        if (before(e, at(k))) {
            sift_up(k, e);
        } else {
            sift_down(k, e);
        }
    }

  private:
    static bool before(const Entry& a, const Entry& b) {
        return a.time < b.time || (a.time == b.time && a.rank < b.rank);
    }

    // Logical node k lives in slot k + offset: its children 4k + 1 … 4k + 4 then sit at bytes
    // 64 (k + 1) … 64 (k + 1) + 63 of the aligned array.
    static constexpr std::size_t offset = 3;
    const Entry& at(std::size_t k) const { return heap_[k + offset]; }

    void place(std::size_t k, const Entry& e) {
        heap_[k + offset] = e;
        where_[e.grain] = static_cast<std::uint32_t>(k);
    }

    void sift_up(std::size_t k, const Entry& e) {
        while (k > 0) {
            const std::size_t parent = (k - 1) / 4;
            if (!before(e, at(parent))) {
                break;
            }
            place(k, at(parent));
            k = parent;
        }
        place(k, e);
    }

    void sift_down(std::size_t k, const Entry& e) {
        const std::size_t n = n_;
        for (;;) {
            const std::size_t first = 4 * k + 1;
            if (first >= n) {
                break;
            }
            std::size_t best = first;
            const std::size_t last = first + 4 < n ? first + 4 : n;
            for (std::size_t c = first + 1; c < last; ++c) {
                if (before(at(c), at(best))) {
                    best = c;
                }
            }
            if (!before(at(best), e)) {
                break;
            }
            place(k, at(best));
            k = best;
        }
        place(k, e);
    }

    std::size_t n_ = 0;
    std::vector<Entry, CacheAligned<Entry>> heap_; // (n + 3) the heap, 16 B a node
    std::vector<std::uint32_t> where_;             // (n) logical node of each grain
};

} // namespace grains::ed
