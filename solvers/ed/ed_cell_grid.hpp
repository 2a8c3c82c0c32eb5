#pragma once
// ed's cell grid: cells of side ≥ a cutoff c, holding grains in singly linked lists, updated one
// grain at a time as events move grains between cells (the neighbour search's grid,
// core/neighbour_search.hpp, is rebuilt as a whole; ed needs O(1) moves).
//
// Geometry, as in the neighbour search: on a periodic axis m_a = floor(L_a / c) cells of side
// L_a / m_a, the last followed by the first under a shift of one period; on another axis the
// cells cover the box (or, without a box, the grains' extent at the start), and the two edge
// cells extend to infinity, so that a grain that leaves the region stays in a cell and the grid
// is still correct (only slower). Two grains closer than c lie in the same or adjacent cells.
//
// The stencil of a cell is its 3^D neighbours with the periodic shift s ∈ {−1, 0, 1}^D that
// brings each next to it (ℓ = x_j + s ⊙ L − x_i for a grain j of that cell). With one or two
// cells on a periodic axis the offsets −1 and +1 reach one cell under two shifts: both images
// are listed, as they must be.
//
// Cell count capped at max_cells_per_grain per grain (a dilute box gets larger cells).
#include "core/boundary.hpp"
#include "core/space.hpp"

#include <algorithm>
#include <array>
#include <cstdint>
#include <span>
#include <vector>

namespace grains::ed {

// Code of a shift s ∈ {−1, 0, 1}^D: Σ (s_a + 1) 3^a; the opposite shift −s has code 3^D − 1 − code.
template <int D>
inline constexpr int shift_codes = D == 2 ? 9 : 27;

template <int D>
inline std::array<int, D> shift_of_code(int code) {
    std::array<int, D> s{};
    for (int a = 0; a < D; ++a, code /= 3) {
        s[a] = code % 3 - 1;
    }
    return s;
}

template <int D>
class CellGrid {
  public:
    static constexpr std::uint32_t empty = 0xffffffffu;
    static constexpr std::size_t max_cells_per_grain = 8;

    struct Neighbour {
        std::uint32_t cell;
        std::uint8_t shift; // shift code
    };

    // Sets up the cells for `grains` grains at `position` (used for the extent of non-periodic
    // axes without a box), cells of side ≥ cutoff; every cell empty.
    void set_up(const Box<D>& box, std::span<const Vec<D>> position, double cutoff);

    // The cell that contains x: clamped into the edge cells on every axis.
    std::uint32_t cell_of_point(const Vec<D>& x) const;

    void insert(std::uint32_t grain, std::uint32_t cell) {
        cell_of_[grain] = cell;
        next_[grain] = head_[cell];
        head_[cell] = grain;
    }
    void remove(std::uint32_t grain) {
        std::uint32_t* link = &head_[cell_of_[grain]];
        while (*link != grain) {
            link = &next_[*link];
        }
        *link = next_[grain];
    }

    std::uint32_t cell(std::uint32_t grain) const { return cell_of_[grain]; }
    std::uint32_t first(std::uint32_t cell) const { return head_[cell]; }
    std::uint32_t next(std::uint32_t grain) const { return next_[grain]; }

    // The 3^D cells around `cell` (itself included) with their shift codes; returns the count.
    int stencil(std::uint32_t cell, std::array<Neighbour, 27>& out) const;

    // Lees–Edwards shear (docs/theory/ed.md, "Lees–Edwards shear"): the images of the rows
    // across the gradient axis 1 are displaced by s_1 Δ along the flow axis 0. A cell of the
    // first or last row (on_gradient_edge) has such rows in its stencil; sheared_stencil gives
    // its rows of s_1 = 0 as stencil() does and, for a row of s_1 ≠ 0, every column whose image
    // overlaps the cell's neighbourhood along axis 0, [(k − 1) h_0, (k + 2) h_0) widened by
    // `margin` ≤ h_0 on each side, with its flow-axis shift s_0 (any integer: a column's image
    // may lie several periods away once Δ is counted). So the stencil stays complete while Δ
    // moves by less than `margin`. At most 9 columns a row (4 + 2 margin/h_0, plus one each side
    // for the rounding of the bounds), 2 such rows (× 3 along axis 2) and 9 others: 63 cells.
    struct ShearedNeighbour {
        std::uint32_t cell;
        std::array<std::int32_t, D> shift;
    };
    static constexpr int max_sheared_stencil = 64;
    bool on_gradient_edge(std::uint32_t cell) const {
        const std::uint32_t k = coordinate(cell, 1);
        return k == 0 || k + 1 == cells_[1];
    }
    int sheared_stencil(std::uint32_t cell, double delta, double margin,
                        std::array<ShearedNeighbour, max_sheared_stencil>& out) const;

    // The cell that `cell` becomes with its coordinate along axis a set from x_a (clamped into
    // the edge cells), and a grain moved to another cell.
    std::uint32_t with_coordinate_of(std::uint32_t cell, int a, double x) const;
    void move_to(std::uint32_t grain, std::uint32_t cell) {
        remove(grain);
        insert(grain, cell);
    }

    // Lower and upper faces of a grain's cell along axis a: −∞ / +∞ for the outer faces of the
    // edge cells of a non-periodic axis.
    double lower_face(std::uint32_t cell, int a) const;
    double upper_face(std::uint32_t cell, int a) const;

    // Moves a grain to the neighbouring cell along axis a (up: towards +a); returns the period
    // crossed, −1, 0 or +1 (+1: the grain left through the upper face of the box and enters
    // cell 0: its coordinate must be lowered by L_a).
    int move_across(std::uint32_t grain, int a, bool up);

    std::array<std::uint32_t, 3> cells_per_axis() const {
        std::array<std::uint32_t, 3> m{};
        for (int a = 0; a < D; ++a) {
            m[a] = cells_[a];
        }
        return m;
    }
    std::size_t cell_count() const { return head_.size(); }
    double cell_size(int a) const { return size_[a]; }

    void resize_grains(std::size_t n) {
        cell_of_.assign(n, 0);
        next_.assign(n, empty);
    }

    // Cell coordinate along axis a, in [0, cells per axis).
    std::uint32_t coordinate(std::uint32_t cell, int a) const {
        return (cell / static_cast<std::uint32_t>(stride_[a])) % cells_[a];
    }

    // The position of a cell along a Morton (Z-order) curve: its coordinates' bits interleaved,
    // 32 bits an axis in 2D, 21 in 3D (a coordinate beyond that is cut to its low bits: the order
    // stays a valid one, only less local). Cells close in space are mostly close along the curve.
    std::uint64_t morton_key(std::uint32_t cell) const {
        if constexpr (D == 2) {
            return spread_2(coordinate(cell, 0)) | (spread_2(coordinate(cell, 1)) << 1);
        } else {
            return spread_3(coordinate(cell, 0)) | (spread_3(coordinate(cell, 1)) << 1) |
                   (spread_3(coordinate(cell, 2)) << 2);
        }
    }

    // The grains renumbered: grain k is the former grain old_of_new[k], in the same cell. Each
    // cell's list is rebuilt in increasing index.
    void renumber(const std::vector<std::uint32_t>& old_of_new) {
        const std::size_t n = old_of_new.size();
        std::vector<std::uint32_t> cell(n);
        for (std::size_t k = 0; k < n; ++k) {
            cell[k] = cell_of_[old_of_new[k]];
        }
        std::fill(head_.begin(), head_.end(), empty);
        for (std::size_t k = n; k-- > 0;) {
            insert(static_cast<std::uint32_t>(k), cell[k]);
        }
    }

  private:
    // x's low 32 bits spread to the even bits of the result.
    static std::uint64_t spread_2(std::uint64_t x) {
        x &= 0xffffffffu;
        x = (x | (x << 16)) & 0x0000ffff0000ffffu;
        x = (x | (x << 8)) & 0x00ff00ff00ff00ffu;
        x = (x | (x << 4)) & 0x0f0f0f0f0f0f0f0fu;
        x = (x | (x << 2)) & 0x3333333333333333u;
        x = (x | (x << 1)) & 0x5555555555555555u;
        return x;
    }
    // x's low 21 bits spread to every third bit of the result.
    static std::uint64_t spread_3(std::uint64_t x) {
        x &= 0x1fffffu;
        x = (x | (x << 32)) & 0x001f00000000ffffu;
        x = (x | (x << 16)) & 0x001f0000ff0000ffu;
        x = (x | (x << 8)) & 0x100f00f00f00f00fu;
        x = (x | (x << 4)) & 0x10c30c30c30c30c3u;
        x = (x | (x << 2)) & 0x1249249249249249u;
        return x;
    }

    std::array<double, D> origin_{};  // lower corner of cell 0
    std::array<double, D> size_{};    // h_a
    std::array<double, D> inverse_{}; // 1 / h_a
    std::array<double, D> upper_{}; // upper end of the last cell (the box's upper on periodic axes)
    std::array<bool, D> periodic_{};
    std::array<std::uint32_t, D> cells_{};
    std::array<std::size_t, D> stride_{};
    std::vector<std::uint32_t> head_;    // (cells) first grain of each cell
    std::vector<std::uint32_t> next_;    // (n) next grain of the same cell
    std::vector<std::uint32_t> cell_of_; // (n)
};

extern template class CellGrid<2>;
extern template class CellGrid<3>;

} // namespace grains::ed
