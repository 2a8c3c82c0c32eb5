#pragma once
// ed's neighbour lists (Smallenburg 2022, §2.2): for every grain, the grains whose list centres
// are closer than r_i + r_j + skin, with the periodic shift of each. The lists are symmetric (j
// in i's list ⇔ i in j's list) and rebuilt one grain at a time, when that grain leaves the ball
// of radius skin/2 around its centre: then two grains that are not listed are at least
// r_i + r_j + skin − skin/2 − skin/2 = r_i + r_j apart, so they cannot touch.
//
// Storage: a fixed stride of K entries per grain (one flat array, no allocation per rebuild), an
// entry being j in its low 27 bits and the shift code (< 27) in the high 5. When a list would
// overflow, K grows for every grain (a re-layout, O(n K), at most a few times in a run: the
// largest count is bounded by the packing).
#include <algorithm>
#include <cstdint>
#include <stdexcept>
#include <vector>

namespace grains::ed {

class NeighbourLists {
  public:
    static constexpr std::uint32_t grain_bits = 27;
    static constexpr std::uint32_t grain_mask = (1u << grain_bits) - 1;
    static constexpr std::size_t max_grains = std::size_t{1} << grain_bits;

    static std::uint32_t grain_of(std::uint32_t entry) { return entry & grain_mask; }
    static std::uint32_t shift_of(std::uint32_t entry) { return entry >> grain_bits; }

    // n grains with empty lists of `capacity` entries.
    void reset(std::size_t n, std::size_t capacity) {
        if (n > max_grains) {
            throw std::length_error("ed neighbour lists hold at most 2^27 grains");
        }
        stride_ = std::max<std::size_t>(capacity, 4);
        count_.assign(n, 0);
        entries_.assign(n * stride_, 0);
    }

    std::uint32_t count(std::uint32_t i) const { return count_[i]; }
    const std::uint32_t* begin(std::uint32_t i) const { return &entries_[i * stride_]; }
    const std::uint32_t* end(std::uint32_t i) const { return begin(i) + count_[i]; }
    std::size_t capacity() const { return stride_; }
    std::uint64_t growths() const { return growths_; }

    void add(std::uint32_t i, std::uint32_t j, std::uint32_t shift) {
        if (count_[i] == stride_) {
            grow();
        }
        entries_[i * stride_ + count_[i]++] = entry_of(j, shift);
    }

    // Removes the entry `entry` (a grain and a shift) from i's list, where it is once: a grain
    // is listed once per shift (the cell stencil gives each image once). The order of the others
    // is not kept.
    void remove(std::uint32_t i, std::uint32_t entry) {
        std::uint32_t* e = &entries_[i * stride_];
        const std::uint32_t last = --count_[i];
        std::uint32_t k = 0;
        while (e[k] != entry) {
            ++k;
        }
        e[k] = e[last];
    }

    // The entry of i's list for grain j at shift code `shift`.
    static std::uint32_t entry_of(std::uint32_t j, std::uint32_t shift) {
        return j | (shift << grain_bits);
    }

    void clear(std::uint32_t i) { count_[i] = 0; }

    // The grains renumbered: grain k is the former grain old_of_new[k] (new_of_old the inverse),
    // its list that of the former grain with every entry renamed. O(n K).
    void renumber(const std::vector<std::uint32_t>& old_of_new,
                  const std::vector<std::uint32_t>& new_of_old) {
        const std::size_t n = count_.size();
        std::vector<std::uint32_t> count(n);
        std::vector<std::uint32_t> entries(n * stride_, 0);
        for (std::size_t k = 0; k < n; ++k) {
            const std::uint32_t old = old_of_new[k];
            count[k] = count_[old];
            const std::uint32_t* from = &entries_[old * stride_];
            std::uint32_t* to = &entries[k * stride_];
            for (std::uint32_t e = 0; e < count[k]; ++e) {
                to[e] = new_of_old[grain_of(from[e])] | (from[e] & ~grain_mask);
            }
        }
        count_.swap(count);
        entries_.swap(entries);
    }

  private:
    void grow() {
        const std::size_t n = count_.size();
        const std::size_t stride = stride_ + stride_ / 2;
        std::vector<std::uint32_t> entries(n * stride, 0);
        for (std::size_t i = 0; i < n; ++i) {
            std::copy_n(&entries_[i * stride_], count_[i], &entries[i * stride]);
        }
        entries_.swap(entries);
        stride_ = stride;
        ++growths_;
    }

    std::size_t stride_ = 0;
    std::vector<std::uint32_t> count_;   // (n)
    std::vector<std::uint32_t> entries_; // (n × stride)
    std::uint64_t growths_ = 0;
};

} // namespace grains::ed
