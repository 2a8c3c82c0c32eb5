#include "core/neighbour_search.hpp"

#include <omp.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <string>

namespace grains {

namespace {

// Cells are made this much (relative) larger than the cutoff, so that rounding in the cell
// coordinate (x − origin) / h and in the branch vector, a few ulps of the coordinates' magnitude,
// can never put two grains that pass the distance test two cells apart. 1e-6 covers boxes up to
// ~1e9 cutoffs across; the cost, a millionth more volume scanned, is nil.
constexpr double cell_slack = 1e-6;

// Below this many grains the threads cost more than they save: each rebuild crosses a dozen
// barriers, microseconds each on an idle machine, and a timeslice each when another process
// holds a core (a 500-grain rebuild measured 40 times slower with two threads on a loaded
// machine); 4096 grains take 0.3 ms (2D) to 0.8 ms (3D) serially.
constexpr std::size_t parallel_grains = 4096;

// Indices are std::uint32_t: the largest grain count a list can address.
constexpr std::size_t max_grains = std::numeric_limits<std::uint32_t>::max();

std::string number(double v) {
    std::ostringstream s;
    s.precision(std::numeric_limits<double>::max_digits10);
    s << v;
    return s.str();
}

[[noreturn]] void fail(const std::string& what) {
    throw std::invalid_argument("neighbour search: " + what);
}

// A contiguous run of cells along one axis, all seen under the same image shift.
struct CellRun {
    std::uint32_t first;
    std::uint32_t last;
    std::int8_t shift;
};

// The runs of cells k − 1, k, k + 1 along an axis of m cells, wrapped with their shift when the
// axis is periodic and cut at the edges otherwise, contiguous cells of equal shift merged. Up to
// three runs: with one or two cells on a periodic axis the same cell appears under several
// shifts, each one an image to examine.
inline int neighbour_runs(std::uint32_t k, std::uint32_t m, bool periodic, CellRun (&runs)[3]) {
    int count = 0;
    for (int o = -1; o <= 1; ++o) {
        std::int64_t c = static_cast<std::int64_t>(k) + o;
        std::int8_t s = 0;
        if (c < 0) {
            if (!periodic) {
                continue;
            }
            c += m;
            s = -1;
        } else if (c >= static_cast<std::int64_t>(m)) {
            if (!periodic) {
                continue;
            }
            c -= m;
            s = 1;
        }
        const auto cell = static_cast<std::uint32_t>(c);
        if (count > 0 && runs[count - 1].shift == s && runs[count - 1].last + 1 == cell) {
            runs[count - 1].last = cell;
        } else {
            runs[count++] = CellRun{cell, cell, s};
        }
    }
    return count;
}

// The runs of cells along axis 0 that a row across the y boundary, displaced along x by s_1 Δ
// (Lees–Edwards), brings next to cell k of a periodic axis of m cells; delta = s_1 Δ / h. A grain j
// whose image x_j + s_0 L_0 + s_1 Δ lies within c of cell k has the unwrapped cell coordinate
// u = (x_j + s_0 L_0 − origin) / h in (k − delta − c/h, k + 1 − delta + c/h), and c/h < 1: u lies
// in the four cells f − 1 … f + 2, f = floor(k − delta). The slack c/h ≤ 1/(1 + 10⁻⁶) absorbs an
// f off by one when rounding moves k − delta across an integer. Unwrapped cell u is cell u − s_0 m
// under the shift s_0 = floor(u / m): the four are four distinct images, even when m < 4. Those
// with |s_0| > 1 are dropped: with |Δ| ≤ L_0/2 and positions in [lower, upper), such an image has
// |ℓ_0| > 2 L_0 − L_0 − L_0/2 = L_0/2 > c. The four cells make at most four runs.
inline int sheared_neighbour_runs(std::uint32_t k, std::uint32_t m, double delta,
                                  CellRun (&runs)[4]) {
    const auto f = static_cast<std::int64_t>(std::floor(static_cast<double>(k) - delta));
    const auto cells = static_cast<std::int64_t>(m);
    int count = 0;
    for (std::int64_t u = f - 1; u <= f + 2; ++u) {
        // floor(u / m) for either sign of u.
        const std::int64_t shift = u >= 0 ? u / cells : -((cells - 1 - u) / cells);
        if (shift < -1 || shift > 1) {
            continue;
        }
        const auto cell = static_cast<std::uint32_t>(u - shift * cells);
        const auto s = static_cast<std::int8_t>(shift);
        if (count > 0 && runs[count - 1].shift == s && runs[count - 1].last + 1 == cell) {
            runs[count - 1].last = cell;
        } else {
            runs[count++] = CellRun{cell, cell, s};
        }
    }
    return count;
}

// Insertion sort of one grain's list by (j, shift): lists are short (a dozen in a dense 3D
// packing) and keys unique, so the result is the same whatever the order the cells gave.
inline void sort_by_j(CandidatePair* first, CandidatePair* last) {
    if (last - first < 2) {
        return;
    }
    for (CandidatePair* p = first + 1; p < last; ++p) {
        const CandidatePair v = *p;
        CandidatePair* q = p;
        while (q > first && v < *(q - 1)) {
            *q = *(q - 1);
            --q;
        }
        *q = v;
    }
}

// Contiguous index range of thread t among nt: deterministic and independent of OpenMP's own
// static schedule, so that concatenating the threads' buffers in thread order gives index order.
inline std::size_t chunk_begin(std::size_t n, int t, int nt) {
    return n * static_cast<std::size_t>(t) / static_cast<std::size_t>(nt);
}

template <class T>
std::size_t bytes(const std::vector<T>& v) {
    return v.capacity() * sizeof(T);
}

} // namespace

template <int D>
typename NeighbourSearch<D>::InputSummary
NeighbourSearch<D>::check_inputs(const Box<D>& box, std::span<const Vec<D>> position,
                                 std::span<const double> diameter, double margin,
                                 double shear_offset) {
    if (position.size() != diameter.size()) {
        fail(std::to_string(position.size()) + " positions but " + std::to_string(diameter.size()) +
             " diameters");
    }
    if (position.size() > max_grains) {
        fail(std::to_string(position.size()) + " grains, more than the " +
             std::to_string(max_grains) + " a 32-bit index addresses");
    }
    if (!(std::isfinite(margin) && margin >= 0.0)) {
        fail("margin = " + number(margin) + ", expected finite and >= 0");
    }
    if (!box.defined && box.any_periodic()) {
        fail("box not defined but an axis is marked periodic");
    }
    if (shear_offset != 0.0) {
        for (int a = 0; a < 2; ++a) {
            if (!(box.defined && box.periodic[a])) {
                fail("shear offset = " + number(shear_offset) + " but axis " + std::to_string(a) +
                     " is not periodic; Lees-Edwards images need periodic axes 0 and 1");
            }
        }
    }
    if (box.defined) {
        for (int a = 0; a < D; ++a) {
            if (!(std::isfinite(box.lower[a]) && std::isfinite(box.upper[a]) &&
                  box.lower[a] <= box.upper[a])) {
                fail("axis " + std::to_string(a) + ": box [" + number(box.lower[a]) + ", " +
                     number(box.upper[a]) + "] is not a finite interval");
            }
        }
        const double half = 0.5 * (box.upper[0] - box.lower[0]);
        if (!(std::abs(shear_offset) <= half)) {
            fail("shear offset = " + number(shear_offset) + " outside [-L_0/2, L_0/2] = [" +
                 number(-half) + ", " + number(half) + "]; wrap it first (wrap_shear_offset)");
        }
    }
    // One parallel pass gathers d_max and the grains' extent and flags bad input; only when
    // something is wrong does a serial pass look for the first offending grain, for the message.
    InputSummary summary;
    const std::size_t n = position.size();
    const int max_threads = omp_get_max_threads();
    std::vector<InputSummary>& partial = thread_summary_;
    partial.assign(static_cast<std::size_t>(max_threads), InputSummary{});
    bool bad = false;
    std::size_t active_threads = 0;
#pragma omp parallel reduction(|| : bad) if (n >= parallel_grains)
    {
        InputSummary local;
        const int t = omp_get_thread_num();
        const int nt = omp_get_num_threads();
        for (std::size_t i = chunk_begin(n, t, nt); i < chunk_begin(n, t + 1, nt); ++i) {
            const double d = diameter[i];
            bad = bad || !(std::isfinite(d) && d >= 0.0);
            local.d_max = std::max(local.d_max, d);
            for (int a = 0; a < D; ++a) {
                const double x = position[i][a];
                bad = bad || !std::isfinite(x) ||
                      (box.defined && box.periodic[a] && !(x >= box.lower[a] && x < box.upper[a]));
                local.low[a] = std::min(local.low[a], x);
                local.high[a] = std::max(local.high[a], x);
            }
        }
        partial[static_cast<std::size_t>(t)] = local;
        if (t == 0) {
            active_threads = static_cast<std::size_t>(nt);
        }
    }
    if (bad) {
        for (std::size_t i = 0; i < n; ++i) {
            if (!(std::isfinite(diameter[i]) && diameter[i] >= 0.0)) {
                fail("grain " + std::to_string(i) + ": diameter = " + number(diameter[i]) +
                     ", expected finite and >= 0");
            }
            for (int a = 0; a < D; ++a) {
                const double x = position[i][a];
                if (!std::isfinite(x)) {
                    fail("grain " + std::to_string(i) + ", axis " + std::to_string(a) +
                         ": position = " + number(x) + ", expected finite");
                }
                if (box.defined && box.periodic[a] && !(x >= box.lower[a] && x < box.upper[a])) {
                    fail("grain " + std::to_string(i) + ", periodic axis " + std::to_string(a) +
                         ": position = " + number(x) + " outside [" + number(box.lower[a]) + ", " +
                         number(box.upper[a]) + "); wrap positions first (Box::wrap)");
                }
            }
        }
    }
    // Minimum and maximum are exact: the combination order does not matter.
    for (const InputSummary& p : std::span(partial).first(active_threads)) {
        summary.d_max = std::max(summary.d_max, p.d_max);
        for (int a = 0; a < D; ++a) {
            summary.low[a] = std::min(summary.low[a], p.low[a]);
            summary.high[a] = std::max(summary.high[a], p.high[a]);
        }
    }
    const double d_max = summary.d_max;
    if (box.defined) {
        const double cutoff = d_max + margin;
        for (int a = 0; a < D; ++a) {
            const double L = box.upper[a] - box.lower[a];
            if (box.periodic[a] && !(L > 2.0 * cutoff)) {
                fail("periodic axis " + std::to_string(a) + ": length L = " + number(L) +
                     " must exceed 2 (d_max + margin) = 2 (" + number(d_max) + " + " +
                     number(margin) + ") = " + number(2.0 * cutoff) +
                     ", or a grain could meet two images of another grain");
            }
        }
    }
    return summary;
}

template <int D>
void NeighbourSearch<D>::set_up_grid(const Box<D>& box, const InputSummary& summary,
                                     std::size_t grains, double cutoff) {
    Grid& g = grid_;
    std::array<double, D> low = summary.low;
    std::array<double, D> high = summary.high;
    // Extent of the grid on each axis: the period, or the grains' extent clipped to the box.
    std::array<double, D> extent;
    for (int a = 0; a < D; ++a) {
        g.periodic[a] = box.defined && box.periodic[a];
        if (g.periodic[a]) {
            g.origin[a] = box.lower[a];
            extent[a] = box.upper[a] - box.lower[a];
            g.period[a] = extent[a];
        } else {
            if (box.defined) {
                low[a] = std::clamp(low[a], box.lower[a], box.upper[a]);
                high[a] = std::clamp(high[a], box.lower[a], box.upper[a]);
            }
            g.origin[a] = low[a];
            extent[a] = high[a] - low[a];
            g.period[a] = 0.0;
        }
    }

    const auto cells_along = [&](double h, int a) {
        if (!(extent[a] > 0.0)) {
            return 1.0;
        }
        // Bounded before any integer conversion: a huge extent is capped below anyway.
        return std::clamp(std::floor(extent[a] / h), 1.0, static_cast<double>(max_grains));
    };
    const double cap = static_cast<double>(
        std::min(max_grains - 1, std::max<std::size_t>(1, max_cells_per_grain * grains)));
    double h = cutoff * (1.0 + cell_slack);
    for (;;) {
        double product = 1.0;
        for (int a = 0; a < D; ++a) {
            product *= cells_along(h, a);
        }
        if (product <= cap) {
            break;
        }
        statistics_.cells_enlarged = true;
        h *= std::max(std::pow(product / cap, 1.0 / D), 1.0 + 1e-3);
    }

    std::size_t stride = 1;
    for (int a = 0; a < D; ++a) {
        const double m = cells_along(h, a);
        g.cells[a] = static_cast<std::uint32_t>(m);
        // h_a = extent / m ≥ h: the cells tile the period exactly on periodic axes.
        const double size = extent[a] > 0.0 ? extent[a] / m : h;
        g.inverse_size[a] = 1.0 / size;
        g.stride[a] = stride;
        stride *= g.cells[a];
        statistics_.cell_size[a] = size;
        statistics_.cells_per_axis[a] = g.cells[a];
    }
    g.total = stride;
    statistics_.cells = stride;
}

template <int D>
void NeighbourSearch<D>::sort_into_cells(std::span<const Vec<D>> position,
                                         std::span<const double> diameter) {
    const Grid& g = grid_;
    const std::size_t n = position.size();
    cell_of_.resize(n);
    sorted_.resize(n);
    cell_start_.resize(g.total + 1);

    // Each grain's cell, then a counting sort, stable in index order so that each cell lists its
    // grains by ascending index: thread t counts the grains of its index range per cell; the
    // grains of cell c from thread t then go after those of cell c from threads 0 … t − 1.
    const int max_threads = omp_get_max_threads();
    thread_cursor_.resize(static_cast<std::size_t>(max_threads) * g.total);
    thread_offset_.assign(static_cast<std::size_t>(max_threads) + 1, 0);
    std::uint32_t fullest = 0;
#pragma omp parallel reduction(max : fullest) if (n >= parallel_grains)
    {
        const int t = omp_get_thread_num();
        const int nt = omp_get_num_threads();
        std::uint32_t* const count = thread_cursor_.data() + static_cast<std::size_t>(t) * g.total;
        std::fill(count, count + g.total, 0u);
        const std::size_t i_begin = chunk_begin(n, t, nt);
        const std::size_t i_end = chunk_begin(n, t + 1, nt);
        for (std::size_t i = i_begin; i < i_end; ++i) {
            std::size_t c = 0;
            for (int a = 0; a < D; ++a) {
                // Clamped in floating point before the conversion: grains outside the grid of
                // a non-periodic axis go to the edge cells, and x = upper − ulp may round to m.
                const double k = std::floor((position[i][a] - g.origin[a]) * g.inverse_size[a]);
                c += static_cast<std::size_t>(std::clamp(k, 0.0, g.cells[a] - 1.0)) * g.stride[a];
            }
            cell_of_[i] = static_cast<std::uint32_t>(c);
            ++count[c];
        }
#pragma omp barrier
        // Cells split among threads for the prefix sum over cells (integers: exact).
        const std::size_t c_begin = chunk_begin(g.total, t, nt);
        const std::size_t c_end = chunk_begin(g.total, t + 1, nt);
        std::size_t sum = 0;
        for (std::size_t c = c_begin; c < c_end; ++c) {
            std::uint32_t in_cell = 0;
            for (int u = 0; u < nt; ++u) {
                in_cell += thread_cursor_[static_cast<std::size_t>(u) * g.total + c];
            }
            fullest = std::max(fullest, in_cell);
            sum += in_cell;
        }
        thread_offset_[static_cast<std::size_t>(t) + 1] = sum;
#pragma omp barrier
#pragma omp single
        for (int u = 0; u < nt; ++u) {
            thread_offset_[static_cast<std::size_t>(u) + 1] +=
                thread_offset_[static_cast<std::size_t>(u)];
        }
        auto slot = static_cast<std::uint32_t>(thread_offset_[static_cast<std::size_t>(t)]);
        for (std::size_t c = c_begin; c < c_end; ++c) {
            cell_start_[c] = slot;
            for (int u = 0; u < nt; ++u) {
                std::uint32_t& cursor = thread_cursor_[static_cast<std::size_t>(u) * g.total + c];
                const std::uint32_t in_cell = cursor;
                cursor = slot;
                slot += in_cell;
            }
        }
        if (t + 1 == nt) {
            cell_start_[g.total] = static_cast<std::uint32_t>(n);
        }
#pragma omp barrier
        for (std::size_t i = i_begin; i < i_end; ++i) {
            SortedGrain& s = sorted_[count[cell_of_[i]]++];
            for (int a = 0; a < D; ++a) {
                s.centre[a] = position[i][a];
            }
            s.radius = 0.5 * diameter[i];
            s.index = static_cast<std::uint32_t>(i);
        }
    }
    statistics_.max_grains_in_cell = fullest;
}

template <int D>
void NeighbourSearch<D>::find_pairs(double margin, double shear_offset) {
    const Grid& g = grid_;
    const std::size_t n = sorted_.size();
    const std::size_t max_threads = static_cast<std::size_t>(omp_get_max_threads());
    if (thread_pairs_.size() < max_threads) {
        thread_pairs_.resize(max_threads);
        thread_hits_.resize(max_threads);
    }
    thread_examined_.assign(max_threads, 0);
    thread_offset_.assign(max_threads + 1, 0);
    pair_count_.resize(n);
    pair_offset_.resize(n);

#pragma omp parallel if (n >= parallel_grains)
    {
        const int t = omp_get_thread_num();
        const int nt = omp_get_num_threads();
        std::vector<CandidatePair>& buffer = thread_pairs_[t];
        std::vector<std::uint64_t>& hits = thread_hits_[t];
        std::size_t used = 0;
        std::size_t examined = 0;
        // Thread t sweeps the cells holding sorted slots [n t / nt, n (t + 1) / nt), rounded to
        // whole cells.
        const auto first_cell = [&](int u) {
            const auto slot = static_cast<std::uint32_t>(chunk_begin(n, u, nt));
            return static_cast<std::size_t>(
                std::lower_bound(cell_start_.begin(), cell_start_.begin() + g.total, slot) -
                cell_start_.begin());
        };
        const std::size_t cell_begin = first_cell(t);
        const std::size_t cell_end = t + 1 == nt ? g.total : first_cell(t + 1);

        // The neighbour cells of one cell as runs of sorted slots, each under one shift.
        struct Segment {
            std::uint32_t begin;
            std::uint32_t end;
            std::array<std::int8_t, 3> shift;
            std::array<double, D> offset;
        };
        // Up to 3 rows along axis 1, times 3 along axis 2, of up to 4 runs along axis 0 (rows
        // across the y boundary under a shear offset; 3 runs otherwise).
        Segment segments[D == 2 ? 12 : 36];
        const bool sheared = shear_offset != 0.0;

        for (std::size_t c = cell_begin; c < cell_end; ++c) {
            if (cell_start_[c] == cell_start_[c + 1]) {
                continue;
            }
            // The 3^D stencil, built once for all the grains of the cell.
            std::array<std::uint32_t, D> k;
            std::size_t rest = c;
            for (int a = D - 1; a >= 0; --a) {
                k[a] = static_cast<std::uint32_t>(rest / g.stride[a]);
                rest -= k[a] * g.stride[a];
            }
            CellRun runs[D][3];
            int run_count[D];
            for (int a = 0; a < D; ++a) {
                run_count[a] = neighbour_runs(k[a], g.cells[a], g.periodic[a], runs[a]);
            }
            // Rows across the y boundary (s_1 = −1, +1), displaced along x by s_1 Δ: only the
            // first and last rows of cells along y have them.
            CellRun sheared_runs[2][4];
            int sheared_count[2] = {0, 0};
            if (sheared && (k[1] == 0 || k[1] + 1 == g.cells[1])) {
                for (int side = 0; side < 2; ++side) {
                    const double s1 = side == 0 ? -1.0 : 1.0;
                    sheared_count[side] = sheared_neighbour_runs(
                        k[0], g.cells[0], s1 * shear_offset * g.inverse_size[0],
                        sheared_runs[side]);
                }
            }
            int segment_count = 0;
            std::size_t candidates = 0;
            // Along axis 0 the cells of a run are contiguous in slot order: one segment each.
            const auto add_row = [&](std::size_t row, std::array<std::int8_t, 3> s,
                                     std::array<double, D> offset) {
                const bool across = sheared && s[1] != 0;
                const CellRun* row_runs = across ? sheared_runs[(s[1] + 1) / 2] : runs[0];
                const int row_run_count = across ? sheared_count[(s[1] + 1) / 2] : run_count[0];
                for (int r = 0; r < row_run_count; ++r) {
                    const CellRun& run = row_runs[r];
                    s[0] = run.shift;
                    // s_0 L_0 + s_1 Δ, the contract's order; with s_1 = 0 or Δ = 0 the second
                    // term is a signed zero and the sum is s_0 L_0 exactly.
                    offset[0] = static_cast<double>(run.shift) * g.period[0];
                    if (across) {
                        offset[0] = offset[0] + static_cast<double>(s[1]) * shear_offset;
                    }
                    Segment& seg = segments[segment_count++];
                    seg.begin = cell_start_[row + run.first];
                    seg.end = cell_start_[row + run.last + 1];
                    seg.shift = s;
                    seg.offset = offset;
                    candidates += seg.end - seg.begin;
                }
            };
            std::array<std::int8_t, 3> s{};
            std::array<double, D> offset{};
            for (int r1 = 0; r1 < run_count[1]; ++r1) {
                const CellRun& y = runs[1][r1];
                s[1] = y.shift;
                offset[1] = static_cast<double>(y.shift) * g.period[1];
                for (std::uint32_t ky = y.first; ky <= y.last; ++ky) {
                    if constexpr (D == 2) {
                        add_row(ky * g.stride[1], s, offset);
                    } else {
                        for (int r2 = 0; r2 < run_count[2]; ++r2) {
                            const CellRun& z = runs[2][r2];
                            s[2] = z.shift;
                            offset[2] = static_cast<double>(z.shift) * g.period[2];
                            for (std::uint32_t kz = z.first; kz <= z.last; ++kz) {
                                add_row(ky * g.stride[1] + kz * g.stride[2], s, offset);
                            }
                        }
                    }
                }
            }
            if (hits.size() < candidates) {
                hits.resize(candidates);
            }

            for (std::uint32_t q = cell_start_[c]; q < cell_start_[c + 1]; ++q) {
                const SortedGrain& gi = sorted_[q];
                const std::uint32_t i = gi.index;
                // Distance tests without branches: every candidate is written, and the write
                // position advances only for those kept (slot and segment in one word: one
                // store per candidate; the pairs are built from the few kept).
                std::uint64_t* hit = hits.data();
                std::size_t found = 0;
                for (int m = 0; m < segment_count; ++m) {
                    const Segment& seg = segments[m];
                    const std::uint64_t tag = static_cast<std::uint64_t>(m) << 32;
                    for (std::uint32_t q2 = seg.begin; q2 < seg.end; ++q2) {
                        const SortedGrain& o = sorted_[q2];
                        double d2 = 0.0;
                        for (int a = 0; a < D; ++a) {
                            const double l = (o.centre[a] + seg.offset[a]) - gi.centre[a];
                            d2 = d2 + l * l;
                        }
                        const double reach = (gi.radius + o.radius) + margin;
                        hit[found] = tag | q2;
                        found += static_cast<std::size_t>((o.index > i) & (d2 < reach * reach));
                    }
                }
                examined += candidates;
                if (buffer.size() < used + found) {
                    buffer.resize(std::max(2 * buffer.size(), used + found + 1024));
                }
                CandidatePair* out = buffer.data() + used;
                for (std::size_t h = 0; h < found; ++h) {
                    out[h].i = i;
                    out[h].j = sorted_[static_cast<std::uint32_t>(hit[h])].index;
                    out[h].shift = segments[hit[h] >> 32].shift;
                }
                sort_by_j(out, out + found);
                pair_count_[i] = static_cast<std::uint32_t>(found);
                used += found;
            }
        }
        thread_examined_[t] = examined;

#pragma omp barrier
        // Exclusive scan of the counts in index order gives each grain's place in the list.
        const std::size_t i_begin = chunk_begin(n, t, nt);
        const std::size_t i_end = chunk_begin(n, t + 1, nt);
        std::size_t sum = 0;
        for (std::size_t i = i_begin; i < i_end; ++i) {
            sum += pair_count_[i];
        }
        thread_offset_[t + 1] = sum;
#pragma omp barrier
#pragma omp single
        {
            for (int u = 0; u < nt; ++u) {
                thread_offset_[u + 1] += thread_offset_[u];
            }
            pairs_.resize(thread_offset_[nt]);
        }
        std::size_t place = thread_offset_[t];
        for (std::size_t i = i_begin; i < i_end; ++i) {
            pair_offset_[i] = place;
            place += pair_count_[i];
        }
#pragma omp barrier
        // Each thread moves its own grains' lists, walking its buffer in the order it wrote it.
        std::size_t read = 0;
        for (std::uint32_t q = cell_start_[cell_begin]; q < cell_start_[cell_end]; ++q) {
            const std::uint32_t i = sorted_[q].index;
            const std::uint32_t count = pair_count_[i];
            std::copy(buffer.data() + read, buffer.data() + read + count,
                      pairs_.data() + pair_offset_[i]);
            read += count;
        }
    }

    std::size_t examined = 0;
    for (std::size_t e : thread_examined_) {
        examined += e;
    }
    statistics_.candidates_examined = examined;
    statistics_.pairs = pairs_.size();
}

template <int D>
void NeighbourSearch<D>::rebuild(const Box<D>& box, std::span<const Vec<D>> position,
                                 std::span<const double> diameter, double margin,
                                 double shear_offset) {
    const InputSummary summary = check_inputs(box, position, diameter, margin, shear_offset);
    const double cutoff = summary.d_max + margin;
    statistics_ = NeighbourSearchStatistics{.rebuilds = statistics_.rebuilds + 1, .cutoff = cutoff};
    if (position.size() < 2 || cutoff == 0.0) {
        // No pair can pass ℓ² < 0, nor exist among fewer than two grains: no grid is built.
        pairs_.clear();
        return;
    }
    set_up_grid(box, summary, position.size(), cutoff);
    sort_into_cells(position, diameter);
    find_pairs(margin, shear_offset);
}

template <int D>
void NeighbourSearch<D>::find_wall_candidates(std::span<const Wall<D>> walls,
                                              std::span<const Vec<D>> wall_point,
                                              std::span<const Vec<D>> position,
                                              std::span<const double> diameter, double margin) {
    if (walls.size() != wall_point.size()) {
        fail(std::to_string(walls.size()) + " walls but " + std::to_string(wall_point.size()) +
             " wall points");
    }
    if (position.size() != diameter.size()) {
        fail(std::to_string(position.size()) + " positions but " + std::to_string(diameter.size()) +
             " diameters");
    }
    if (position.size() > max_grains || walls.size() > max_grains) {
        fail("more grains or walls than a 32-bit index addresses");
    }
    if (!(std::isfinite(margin) && margin >= 0.0)) {
        fail("margin = " + number(margin) + ", expected finite and >= 0");
    }
    const std::size_t n = position.size();
    const std::size_t max_threads = static_cast<std::size_t>(omp_get_max_threads());
    if (thread_walls_.size() + 1 < max_threads) {
        thread_walls_.resize(max_threads - 1);
    }
    thread_offset_.assign(max_threads + 1, 0);

#pragma omp parallel if (n * walls.size() >= parallel_grains)
    {
        const int t = omp_get_thread_num();
        const int nt = omp_get_num_threads();
        std::vector<WallCandidate>& out = t == 0 ? wall_candidates_ : thread_walls_[t - 1];
        out.clear();
        for (std::size_t i = chunk_begin(n, t, nt); i < chunk_begin(n, t + 1, nt); ++i) {
            const double reach = 0.5 * diameter[i] + margin;
            for (std::size_t w = 0; w < walls.size(); ++w) {
                // (x − p) · n summed over axes in order.
                double gap = 0.0;
                for (int a = 0; a < D; ++a) {
                    gap = gap + (position[i][a] - wall_point[w][a]) * walls[w].normal[a];
                }
                if (gap < reach) {
                    out.push_back(WallCandidate{static_cast<std::uint32_t>(i),
                                                static_cast<std::uint32_t>(w)});
                }
            }
        }
#pragma omp barrier
#pragma omp single
        {
            thread_offset_[1] = wall_candidates_.size();
            for (int u = 1; u < nt; ++u) {
                thread_offset_[u + 1] = thread_offset_[u] + thread_walls_[u - 1].size();
            }
            wall_candidates_.resize(thread_offset_[nt]);
        }
        if (t > 0) {
            std::copy(out.begin(), out.end(), wall_candidates_.begin() + thread_offset_[t]);
        }
    }
}

template <int D>
std::size_t NeighbourSearch<D>::reserved_bytes() const {
    std::size_t total = bytes(cell_of_) + bytes(cell_start_) + bytes(thread_cursor_) +
                        bytes(thread_summary_) + bytes(sorted_) + bytes(pairs_) +
                        bytes(pair_count_) + bytes(pair_offset_) + bytes(thread_pairs_) +
                        bytes(thread_hits_) + bytes(thread_examined_) + bytes(thread_offset_) +
                        bytes(wall_candidates_) + bytes(thread_walls_);
    for (const auto& v : thread_pairs_) {
        total += bytes(v);
    }
    for (const auto& v : thread_hits_) {
        total += bytes(v);
    }
    for (const auto& v : thread_walls_) {
        total += bytes(v);
    }
    return total;
}

template class NeighbourSearch<2>;
template class NeighbourSearch<3>;

} // namespace grains
