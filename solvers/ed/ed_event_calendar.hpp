#pragma once
// One of ed's event calendars: a calendar queue holding one event time per grain, O(1) per
// operation on average (after R. Brown, Commun. ACM 31 (1988) 1220, in the form of G. Paul, J.
// Comput. Phys. 221 (2007) 615 and F. Smallenburg, Eur. Phys. J. E 45 (2022) 22: a sorted near
// future and unsorted buckets for the rest).
//
// Time is cut into blocks of width w, block b = ⌊(t − t_0)/w⌋. The current block's events are in a
// small indexed 4-ary heap (ordered by (time, rank), the rank being the grain's scene index,
// which `relabel` keeps when the engine renumbers its grains); the next M − 1 blocks each have an
// unsorted doubly linked list of grains (a bucket, O(1) insertion and removal); later events are
// in an overflow list, and events at +∞ in a list of their own. When the heap runs dry the next
// block's bucket is poured into it; every M blocks the overflow list is sorted out again. The
// keys (time, rank) are all distinct, so events come out in exactly the order of the heap of
// ed_event_heap.hpp: the calendar changes the cost, never the trajectory.
//
// The width adapts: w is set from the grains' event times when the calendar is filled (the mean
// distance to the next event of a grain, times target_per_block / n), and re-set, by re-filling
// the calendar, when a whole turn of the ring has held on average fewer than a quarter or more
// than four times target_per_block events per block. A re-fill is O(n) after a turn of M blocks,
// that is after about M · target_per_block events: O(1) per event.
//
// ed runs with the heap (ed_engine.hpp, `Calendar`): on ed's events the calendar queue was no
// faster at 10⁴ and 10⁵ grains and slower at 10⁶ (docs/theory/ed.md, "Event calendar"); it is
// kept, tested, for that comparison (-DGRAINS_ED_CALENDAR_QUEUE).
#include "solvers/ed/ed_aligned.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

namespace grains::ed {

class EventCalendar {
  public:
    struct Entry {
        double time;
        std::uint32_t grain; // the engine's index
        std::uint32_t rank;  // the scene's index: the tie-break
    };
    static_assert(sizeof(Entry) == 16);

    // Events per block the width aims at: the heap of the current block stays within a few
    // cache lines (Smallenburg finds the cost flat from 5 to 500 events a block).
    static constexpr double target_per_block = 48.0;

    // n grains, every one at time +∞.
    void reset(std::size_t n) {
        n_ = n;
        time_.assign(n, infinity);
        rank_.resize(n);
        place_.assign(n, never_place);
        next_.assign(n, none);
        prev_.assign(n, none);
        heap_.clear();
        heap_.reserve(64);
        never_head_ = none;
        for (std::uint32_t i = 0; i < n; ++i) {
            rank_[i] = i;
            link(never_head_, i);
        }
        overflow_head_ = none;
        buckets_.clear();
        ring_events_ = 0;
        base_ = 0.0;
        width_ = 0.0; // set by the first refill
        current_ = 0;
        turn_events_ = 0;
        pending_refill_ = true;
    }

    bool empty() const { return n_ == 0; }
    double time_of(std::uint32_t grain) const { return time_[grain]; }

    // The earliest (time, grain); (+∞, ·) when every grain is at +∞.
    const Entry& top() {
        if (pending_refill_) {
            refill();
        }
        while (heap_.empty() && overflow_or_buckets_left()) {
            next_block();
        }
        return heap_.empty() ? never_entry_ : heap_[0];
    }

    void set(std::uint32_t grain, double time) {
        remove(grain);
        time_[grain] = time;
        insert(grain);
        ++turn_events_;
    }

    // Grain g becomes grain new_of_old[g], keeping its time and rank: the calendar is re-filled,
    // O(n); the order of events does not change (the keys do not).
    void relabel(const std::vector<std::uint32_t>& new_of_old) {
        std::vector<double> time(n_);
        std::vector<std::uint32_t> rank(n_);
        for (std::size_t g = 0; g < n_; ++g) {
            time[new_of_old[g]] = time_[g];
            rank[new_of_old[g]] = rank_[g];
        }
        reset(n_);
        rank_.swap(rank);
        for (std::uint32_t i = 0; i < n_; ++i) {
            set(i, time[i]);
        }
    }

  private:
    static constexpr double infinity = std::numeric_limits<double>::infinity();
    static constexpr std::uint32_t none = 0xffffffffu;
    // place_: a heap slot (≥ 0), or one of these.
    static constexpr std::int64_t never_place = -1;
    static constexpr std::int64_t overflow_place = -2;
    static constexpr std::int64_t bucket_place = -3; // −3 − k for bucket k

    static bool before(const Entry& a, const Entry& b) {
        return a.time < b.time || (a.time == b.time && a.rank < b.rank);
    }

    void link(std::uint32_t& head, std::uint32_t i) {
        next_[i] = head;
        prev_[i] = none;
        if (head != none) {
            prev_[head] = i;
        }
        head = i;
    }
    void unlink(std::uint32_t& head, std::uint32_t i) {
        if (prev_[i] != none) {
            next_[prev_[i]] = next_[i];
        } else {
            head = next_[i];
        }
        if (next_[i] != none) {
            prev_[next_[i]] = prev_[i];
        }
    }

    // Block number of a time, clamped far beyond the ring for huge times.
    std::int64_t block_of(double t) const {
        const double b = std::floor((t - base_) / width_);
        return b < 4.0e18 ? static_cast<std::int64_t>(b) : std::int64_t{4} << 60;
    }

    void insert(std::uint32_t i) {
        const double t = time_[i];
        if (!(t < infinity)) {
            place_[i] = never_place;
            link(never_head_, i);
            return;
        }
        if (pending_refill_) {
            place_[i] = overflow_place; // sorted out by the refill
            link(overflow_head_, i);
            return;
        }
        const std::int64_t b = block_of(t);
        if (b <= current_) {
            heap_push(i);
        } else if (b < current_ + static_cast<std::int64_t>(buckets_.size())) {
            const std::size_t k = static_cast<std::size_t>(b) % buckets_.size();
            place_[i] = bucket_place - static_cast<std::int64_t>(k);
            link(buckets_[k], i);
            ++ring_events_;
        } else {
            place_[i] = overflow_place;
            link(overflow_head_, i);
        }
    }

    void remove(std::uint32_t i) {
        const std::int64_t p = place_[i];
        if (p >= 0) {
            heap_erase(static_cast<std::size_t>(p));
        } else if (p == never_place) {
            unlink(never_head_, i);
        } else if (p == overflow_place) {
            unlink(overflow_head_, i);
        } else {
            unlink(buckets_[static_cast<std::size_t>(bucket_place - p)], i);
            --ring_events_;
        }
    }

    bool overflow_or_buckets_left() const {
        return overflow_head_ != none || ring_events_ > 0 || pending_refill_;
    }

    // Pours the next block's bucket into the heap; every M blocks, sorts out the overflow list,
    // and after a turn whose blocks were too full or too empty, re-fills with a new width.
    void next_block() {
        ++current_;
        const std::size_t M = buckets_.size();
        if (current_ % static_cast<std::int64_t>(M) == 0) {
            const double per_block = static_cast<double>(turn_events_) / static_cast<double>(M);
            turn_events_ = 0;
            if (per_block < 0.25 * target_per_block || per_block > 4.0 * target_per_block) {
                pending_refill_ = true;
                refill();
                return;
            }
            std::uint32_t i = overflow_head_;
            overflow_head_ = none;
            while (i != none) {
                const std::uint32_t after = next_[i];
                insert(i);
                i = after;
            }
        }
        const std::size_t k = static_cast<std::size_t>(current_) % M;
        std::uint32_t i = buckets_[k];
        buckets_[k] = none;
        while (i != none) {
            const std::uint32_t after = next_[i];
            --ring_events_;
            heap_push(i);
            i = after;
        }
    }

    // Re-builds the ring from every finite event: width from the mean distance of the events
    // to the earliest one, origin at the earliest event.
    void refill() {
        pending_refill_ = false;
        std::vector<std::uint32_t>& all = scratch_;
        all.clear();
        for (std::uint32_t i = overflow_head_; i != none; i = next_[i]) {
            all.push_back(i);
        }
        for (std::uint32_t h : buckets_) {
            for (std::uint32_t i = h; i != none; i = next_[i]) {
                all.push_back(i);
            }
        }
        for (const Entry& e : heap_) {
            all.push_back(e.grain);
        }
        overflow_head_ = none;
        heap_.clear();
        double earliest = infinity, sum = 0.0;
        for (std::uint32_t i : all) {
            earliest = std::min(earliest, time_[i]);
        }
        for (std::uint32_t i : all) {
            sum += time_[i] - earliest;
        }
        const double count = static_cast<double>(all.size());
        const double mean = count > 0 ? sum / count : 0.0;
        width_ = mean > 0.0 ? mean * target_per_block / std::max(count, 1.0) : 1.0;
        // The ring covers about 8 mean distances: the overflow holds the few beyond.
        const std::size_t M = std::max<std::size_t>(
            16, static_cast<std::size_t>(8.0 * std::max(count, 1.0) / target_per_block));
        buckets_.assign(M, none);
        ring_events_ = 0;
        base_ = count > 0 ? earliest : 0.0;
        current_ = 0;
        turn_events_ = 0;
        for (std::uint32_t i : all) {
            insert(i);
        }
    }

    // Indexed 4-ary heap of the current block.
    void heap_place(std::size_t k, const Entry& e) {
        heap_[k] = e;
        place_[e.grain] = static_cast<std::int64_t>(k);
    }
    void heap_push(std::uint32_t i) {
        heap_.push_back({time_[i], i, rank_[i]});
        sift_up(heap_.size() - 1, heap_.back());
    }
    void heap_erase(std::size_t k) {
        const Entry last = heap_.back();
        heap_.pop_back();
        if (k == heap_.size()) {
            return;
        }
        if (k > 0 && before(last, heap_[(k - 1) / 4])) {
            sift_up(k, last);
        } else {
            sift_down(k, last);
        }
    }
    void sift_up(std::size_t k, const Entry e) {
        while (k > 0) {
            const std::size_t parent = (k - 1) / 4;
            if (!before(e, heap_[parent])) {
                break;
            }
            heap_place(k, heap_[parent]);
            k = parent;
        }
        heap_place(k, e);
    }
    void sift_down(std::size_t k, const Entry e) {
        const std::size_t n = heap_.size();
        for (;;) {
            const std::size_t first = 4 * k + 1;
            if (first >= n) {
                break;
            }
            std::size_t best = first;
            const std::size_t last = std::min(first + 4, n);
            for (std::size_t c = first + 1; c < last; ++c) {
                if (before(heap_[c], heap_[best])) {
                    best = c;
                }
            }
            if (!before(heap_[best], e)) {
                break;
            }
            heap_place(k, heap_[best]);
            k = best;
        }
        heap_place(k, e);
    }

    std::size_t n_ = 0;
    std::vector<double> time_;                     // (n) event time of each grain
    std::vector<std::uint32_t> rank_;              // (n) scene index of each grain
    std::vector<std::int64_t> place_;              // (n) heap slot, or bucket / overflow / never
    std::vector<std::uint32_t> next_;              // (n) list links (buckets, overflow, never)
    std::vector<std::uint32_t> prev_;              // (n)
    std::vector<Entry, CacheAligned<Entry>> heap_; // the current block
    std::vector<std::uint32_t> buckets_;           // (M) heads of the next blocks' lists
    std::vector<std::uint32_t> scratch_;           // refill
    std::uint32_t overflow_head_ = none;
    std::uint32_t never_head_ = none;
    double base_ = 0.0;        // t_0: start of block 0
    double width_ = 1.0;       // w
    std::int64_t current_ = 0; // the current block
    std::uint64_t turn_events_ = 0;
    std::size_t ring_events_ = 0; // events in the buckets
    bool pending_refill_ = true;
    Entry never_entry_{infinity, 0, 0};
};

} // namespace grains::ed
