#pragma once
// Neighbour search: the candidate pairs of grains that may touch, by cell lists (linked cells),
// for polydisperse disks (D = 2) and spheres (D = 3) in a box with periodic axes.
//
// Contract. For grains i < j, diameters d_i, d_j and an image shift s ∈ {−1, 0, 1}^D, nonzero
// only on periodic axes (core/boundary.hpp), and the Lees–Edwards shear offset Δ (0 without
// shear; core/cell.hpp), the branch vector and the test are
//     ℓ_0 = (x_j,0 + (s_0 L_0 + s_1 Δ)) − x_i,0       (L_a = upper_a − lower_a)
//     ℓ_a = (x_j,a + s_a L_a) − x_i,a                 (a ≥ 1)
//     ℓ_0² + ℓ_1² [+ ℓ_2²]  <  ((d_i / 2 + d_j / 2) + margin)²
// evaluated in that order of operations (sums left to right, s_a L_a and s_1 Δ as products of
// doubles, exact since s_a ∈ {−1, 0, 1}), so that a caller can reproduce every decision bitwise.
// With Δ = 0 the term s_1 Δ is a signed zero and ℓ_0 = (x_j,0 + s_0 L_0) − x_i,0 exactly. Every
// pair (i, j, s) that passes is listed once, and only those; the list is sorted by (i, j, s):
// grouped by i ascending, the order in which the contact network merges a new list with the
// previous one. Grain–wall candidates are listed likewise, sorted by (grain, wall).
//
// Algorithm (O(n) per rebuild; docs/neighbour-search.md has the measurements behind it):
//   1. Grid. Cutoff c = d_max + margin; cells of size h_a ≥ c (1 + 10⁻⁶) on every axis, so that
//      two grains closer than c lie in the same or adjacent cells, whatever the rounding. On a
//      periodic axis h_a = L_a / floor(L_a / h) divides the period: cell m_a − 1 is followed by
//      cell 0 under a shift of one period. On other axes the grid spans the grains' extent,
//      clipped to the box when it is defined; grains outside are clamped into the edge cells,
//      which keeps every pair in adjacent cells (the clamp is monotone). At most
//      max_cells_per_grain cells per grain: in a huge sparse box the cells are enlarged.
//   2. Counting sort of the grains by cell into a compressed row of cells (cell_start, then the
//      grains of each cell by ascending index), their centres and radii gathered into cell order
//      so that the grains of a row of cells along axis 0 are contiguous in memory.
//   3. Scan in cell order. For each non-empty cell, the 3^D cells around it are gathered once as
//      runs of slots, each with the shift that brings it next to the cell (with one or two
//      cells on a periodic axis, offsets −1 and +1 reach the same cell under different shifts:
//      every image is examined, the test keeps the right one). Under a shear offset the rows
//      across the y boundary (s_1 ≠ 0) are displaced by s_1 Δ along x: for the cells of the first
//      and last rows along y, those rows contribute the four cells along x that the displaced
//      row overlaps, each with its own s_0 (docs/neighbour-search.md). Each grain i of the cell
//      tests every grain of these runs, keeps j > i that pass (branch-free compaction), and sorts
//      its short list by (j, s). Cell order, not index order, so that neighbouring cells stay in
//      cache whatever the numbering of the grains.
//   4. Placement. An exclusive scan of the per-grain counts in index order gives each grain's
//      place in the list; the lists are copied there.
//   Steps 2–4 run on OpenMP threads over contiguous ranges of grains or cells, and write only
//   integers whose values do not depend on the split: the list is the same for any number of
//   threads.
//
// Preconditions (std::invalid_argument naming the axis, the grain and the numbers): positions
// finite, and in [lower, upper) on periodic axes (State keeps them wrapped); diameters finite
// and ≥ 0; margin finite and ≥ 0; one diameter per position; on every periodic axis
// L_a > 2 (d_max + margin), so that a grain never meets two images of the same grain nor its own
// image, which makes (i, j) unique in the list and s ∈ {−1, 0, 1}^D sufficient. A nonzero shear
// offset needs axes 0 and 1 periodic and |Δ| ≤ L_0 / 2 (then s ∈ {−1, 0, 1}^D still suffices: an
// image with |s_0| ≥ 2 is more than L_0 / 2 away along x).
//
// Buffers are kept across rebuilds: after the first rebuild of a given configuration, a rebuild
// of the same size allocates nothing.
#include "core/boundary.hpp"
#include "core/space.hpp"

#include <array>
#include <compare>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <span>
#include <vector>

namespace grains {

// A pair of grains i < j that may touch, with the periodic image s of j seen from i:
// ℓ = x_j + s ⊙ L + s_1 Δ e_0 − x_i (Δ the shear offset of the rebuild, 0 without shear).
// Components of shift past D are zero.
struct CandidatePair {
    std::uint32_t i = 0;
    std::uint32_t j = 0;
    std::array<std::int8_t, 3> shift{};

    friend constexpr auto operator<=>(const CandidatePair&, const CandidatePair&) = default;
};

static_assert(sizeof(CandidatePair) == 12, "candidate pairs are stored by the million: keep 12 B");

// A grain that may touch a wall: (x − p) · n < d / 2 + margin.
struct WallCandidate {
    std::uint32_t grain = 0;
    std::uint32_t wall = 0;

    friend constexpr auto operator<=>(const WallCandidate&, const WallCandidate&) = default;
};

// What the last rebuild did; axes past D are left at zero.
struct NeighbourSearchStatistics {
    std::uint64_t rebuilds = 0;                    // rebuild() calls since construction
    double cutoff = 0.0;                           // d_max + margin (length)
    std::array<double, 3> cell_size{};             // h_a (length)
    std::array<std::uint32_t, 3> cells_per_axis{}; // m_a
    std::size_t cells = 0;                         // ∏ m_a
    bool cells_enlarged = false;         // cap on the cell count reached: h_a > c·(1+slack)
    std::size_t max_grains_in_cell = 0;  // the fullest cell
    std::size_t candidates_examined = 0; // grains met in the scanned cells, all i
    std::size_t pairs = 0;               // pairs listed
};

template <int D>
class NeighbourSearch {
  public:
    static_assert(D == 2 || D == 3, "grains are disks (D = 2) or spheres (D = 3)");

    // Cap on the number of cells, per grain. A dense packing needs fewer than one cell per
    // grain; in a dilute box, cells are enlarged until the cap holds, trading empty cells
    // (memory, prefix sums) for distance tests (docs/neighbour-search.md gives the measurement).
    static constexpr std::size_t max_cells_per_grain = 4;

    // Lists every pair (i < j, s) with |x_j + s ⊙ L + s_1 Δ e_0 − x_i| < (d_i + d_j)/2 + margin
    // (the exact test is in the header comment), sorted by (i, j, s). shear_offset is the
    // Lees–Edwards offset Δ (length) of the images across the y boundary; 0 (the default) is a
    // plain periodic box, and gives the list of a search without shear bitwise. Throws
    // std::invalid_argument when a precondition fails, before anything is changed: the previous
    // list stays.
    void rebuild(const Box<D>& box, std::span<const Vec<D>> position,
                 std::span<const double> diameter, double margin, double shear_offset = 0.0);
    std::span<const CandidatePair> pairs() const { return pairs_; }

    // Lists every (grain, wall) with (x − p_w) · n_w < d / 2 + margin, sorted by (grain, wall);
    // p_w = wall_point[w] is the wall's current reference point, n_w = walls[w].normal. Walls are
    // tested against the stored (wrapped) positions, without periodic images: a wall bounds a
    // non-periodic axis. O(n × walls).
    void find_wall_candidates(std::span<const Wall<D>> walls, std::span<const Vec<D>> wall_point,
                              std::span<const Vec<D>> position, std::span<const double> diameter,
                              double margin);
    std::span<const WallCandidate> wall_candidates() const { return wall_candidates_; }

    const NeighbourSearchStatistics& statistics() const { return statistics_; }

    // Bytes reserved by every internal buffer: unchanged by a rebuild that needs no more room.
    std::size_t reserved_bytes() const;

  private:
    // A grain's centre and radius in cell order, with its index: the inner loop reads only this.
    struct SortedGrain {
        std::array<double, D> centre;
        double radius;
        std::uint32_t index;
    };
    static_assert(sizeof(SortedGrain) == 8 * (D + 2), "the scan reads 32 B (2D) or 40 B (3D)");

    struct Grid {
        std::array<double, D> origin{};       // lower corner of cell 0 (length)
        std::array<double, D> inverse_size{}; // 1 / h_a
        std::array<double, D> period{};       // L_a on periodic axes, 0 elsewhere
        std::array<bool, D> periodic{};
        std::array<std::uint32_t, D> cells{}; // m_a
        std::array<std::size_t, D> stride{};  // linear cell index = Σ k_a stride_a
        std::size_t total = 0;
    };

    // What one pass over the input learns: the largest diameter and the grains' extent.
    struct InputSummary {
        double d_max = 0.0;
        std::array<double, D> low = filled(std::numeric_limits<double>::infinity());
        std::array<double, D> high = filled(-std::numeric_limits<double>::infinity());
    };
    static constexpr std::array<double, D> filled(double v) {
        std::array<double, D> a;
        a.fill(v);
        return a;
    }

    InputSummary check_inputs(const Box<D>& box, std::span<const Vec<D>> position,
                              std::span<const double> diameter, double margin, double shear_offset);
    void set_up_grid(const Box<D>& box, const InputSummary& summary, std::size_t grains,
                     double cutoff);
    void sort_into_cells(std::span<const Vec<D>> position, std::span<const double> diameter);
    void find_pairs(double margin, double shear_offset);

    Grid grid_;
    std::vector<std::uint32_t> cell_of_;    // (n) linear cell index of each grain
    std::vector<std::uint32_t> cell_start_; // (cells + 1) first sorted slot of each cell
    std::vector<std::uint32_t>
        thread_cursor_;                     // (threads × cells) counts, then cursors, of the sort
    std::vector<SortedGrain> sorted_;       // (n) grains in cell order
    std::vector<CandidatePair> pairs_;      // the list
    std::vector<std::uint32_t> pair_count_; // (n) pairs of each grain i
    std::vector<std::size_t> pair_offset_;  // (n) where grain i's pairs start in the list
    std::vector<std::vector<CandidatePair>> thread_pairs_; // (threads) pairs in cell order
    std::vector<std::vector<std::uint64_t>> thread_hits_;  // (threads) one grain's kept slots
    std::vector<std::size_t> thread_examined_;             // per-thread statistics
    std::vector<InputSummary> thread_summary_;             // (threads) partial input scans
    std::vector<std::size_t> thread_offset_;               // where each thread's buffer goes
    std::vector<WallCandidate> wall_candidates_;
    std::vector<std::vector<WallCandidate>> thread_walls_;
    NeighbourSearchStatistics statistics_;
};

extern template class NeighbourSearch<2>;
extern template class NeighbourSearch<3>;

} // namespace grains
