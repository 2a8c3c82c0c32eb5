#include "solvers/ed/ed_cell_grid.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace grains::ed {

template <int D>
void CellGrid<D>::set_up(const Box<D>& box, std::span<const Vec<D>> position, double cutoff) {
    const std::size_t n = position.size();
    // 10⁻⁶ of slack: two grains closer than the cutoff must never be two cells apart, whatever
    // the rounding of their cell coordinates.
    const double h = cutoff * (1.0 + 1e-6);
    std::array<double, D> low{}, high{};
    for (int a = 0; a < D; ++a) {
        if (box.defined) {
            low[a] = box.lower[a];
            high[a] = box.upper[a];
        } else {
            low[a] = std::numeric_limits<double>::infinity();
            high[a] = -std::numeric_limits<double>::infinity();
            for (const Vec<D>& x : position) {
                low[a] = std::min(low[a], x[a]);
                high[a] = std::max(high[a], x[a]);
            }
            if (n == 0) {
                low[a] = 0.0;
                high[a] = 0.0;
            }
        }
    }
    // Cells per axis from the cutoff, then enlarged together until the cap holds.
    const double cap = static_cast<double>(std::max<std::size_t>(1, max_cells_per_grain * n));
    double scale = 1.0;
    for (;;) {
        double total = 1.0;
        for (int a = 0; a < D; ++a) {
            const double extent = high[a] - low[a];
            const double m = std::max(1.0, std::floor(extent / (h * scale)));
            total *= m;
        }
        if (total <= cap) {
            break;
        }
        scale *= 1.25;
    }
    std::size_t total = 1;
    for (int a = 0; a < D; ++a) {
        periodic_[a] = box.defined && box.periodic[a];
        const double extent = high[a] - low[a];
        const double m = std::max(1.0, std::floor(extent / (h * scale)));
        cells_[a] = static_cast<std::uint32_t>(m);
        origin_[a] = low[a];
        upper_[a] = high[a];
        size_[a] = cells_[a] > 1 || periodic_[a] ? extent / m : std::max(extent, h * scale);
        inverse_[a] = size_[a] > 0.0 ? 1.0 / size_[a] : 0.0;
        stride_[a] = total;
        total *= cells_[a];
    }
    head_.assign(total, empty);
    resize_grains(n);
}

template <int D>
std::uint32_t CellGrid<D>::cell_of_point(const Vec<D>& x) const {
    std::size_t cell = 0;
    for (int a = 0; a < D; ++a) {
        const double k = std::floor((x[a] - origin_[a]) * inverse_[a]);
        const double last = static_cast<double>(cells_[a] - 1);
        // Clamped: outside the region on a non-periodic axis (edge cells are unbounded), or a
        // hair outside the period by round-off.
        const double clamped = std::isnan(k) ? 0.0 : std::min(std::max(k, 0.0), last);
        cell += static_cast<std::size_t>(clamped) * stride_[a];
    }
    return static_cast<std::uint32_t>(cell);
}

template <int D>
int CellGrid<D>::stencil(std::uint32_t cell, std::array<Neighbour, 27>& out) const {
    // Per axis, the (coordinate, shift) of offsets −1, 0, +1 that exist.
    std::array<std::array<std::uint32_t, 3>, D> coordinate_of{};
    std::array<std::array<int, 3>, D> shift_of{};
    std::array<int, D> count{};
    for (int a = 0; a < D; ++a) {
        const std::int64_t k = coordinate(cell, a);
        const std::int64_t m = cells_[a];
        for (int o = -1; o <= 1; ++o) {
            std::int64_t c = k + o;
            int s = 0;
            if (c < 0 || c >= m) {
                if (!periodic_[a]) {
                    continue;
                }
                s = c < 0 ? -1 : 1;
                c -= s * m;
            }
            coordinate_of[a][count[a]] = static_cast<std::uint32_t>(c);
            shift_of[a][count[a]] = s;
            ++count[a];
        }
    }
    int total = 0;
    if constexpr (D == 2) {
        for (int y = 0; y < count[1]; ++y) {
            for (int x = 0; x < count[0]; ++x) {
                out[total++] = {
                    static_cast<std::uint32_t>(coordinate_of[0][x] * stride_[0] +
                                               coordinate_of[1][y] * stride_[1]),
                    static_cast<std::uint8_t>((shift_of[0][x] + 1) + 3 * (shift_of[1][y] + 1))};
            }
        }
    } else {
        for (int z = 0; z < count[2]; ++z) {
            for (int y = 0; y < count[1]; ++y) {
                for (int x = 0; x < count[0]; ++x) {
                    out[total++] = {static_cast<std::uint32_t>(coordinate_of[0][x] * stride_[0] +
                                                               coordinate_of[1][y] * stride_[1] +
                                                               coordinate_of[2][z] * stride_[2]),
                                    static_cast<std::uint8_t>((shift_of[0][x] + 1) +
                                                              3 * (shift_of[1][y] + 1) +
                                                              9 * (shift_of[2][z] + 1))};
                }
            }
        }
    }
    return total;
}

template <int D>
int CellGrid<D>::sheared_stencil(std::uint32_t cell, double delta, double margin,
                                 std::array<ShearedNeighbour, max_sheared_stencil>& out) const {
    static_assert(D >= 2, "Lees–Edwards shear needs a gradient axis");
    std::array<Neighbour, 27> base;
    const int count = stencil(cell, base);
    const std::uint32_t k0 = coordinate(cell, 0);
    const std::int64_t m0 = cells_[0];
    int total = 0;
    for (int c = 0; c < count; ++c) {
        const std::array<int, D> s = shift_of_code<D>(base[c].shift);
        if (s[1] == 0) {
            ShearedNeighbour& o = out[total++];
            o.cell = base[c].cell;
            for (int a = 0; a < D; ++a) {
                o.shift[a] = s[a];
            }
            continue;
        }
        // A sliding row: its entry of axis-0 offset 0 (column k0, shift 0, one per row) stands
        // for the row.
        if (s[0] != 0 || coordinate(base[c].cell, 0) != k0) {
            continue;
        }
        const std::uint32_t row = base[c].cell - k0 * static_cast<std::uint32_t>(stride_[0]);
        // Column c' (extended past the period) has its image in
        // [c' h + s_1 Δ, (c' + 1) h + s_1 Δ): it meets [(k0 − 1) h − margin, (k0 + 2) h + margin)
        // for c' from k0 − 2 − (s_1 Δ + margin)/h to k0 + 2 + (margin − s_1 Δ)/h, exclusive;
        // the floor and ceiling take one column more on each side, against rounding.
        const double shifted = s[1] * delta * inverse_[0];
        const double reach = margin * inverse_[0];
        const auto lo = static_cast<std::int64_t>(std::floor(k0 - 2.0 - shifted - reach));
        const auto hi = static_cast<std::int64_t>(std::ceil(k0 + 2.0 - shifted + reach));
        for (std::int64_t col = lo; col <= hi; ++col) {
            const std::int64_t q = col >= 0 ? col / m0 : -((-col + m0 - 1) / m0);
            const std::int64_t column = col - q * m0;
            ShearedNeighbour& o = out[total++];
            o.cell =
                row + static_cast<std::uint32_t>(column * static_cast<std::int64_t>(stride_[0]));
            o.shift[0] = static_cast<std::int32_t>(q);
            for (int a = 1; a < D; ++a) {
                o.shift[a] = s[a];
            }
        }
    }
    return total;
}

template <int D>
std::uint32_t CellGrid<D>::with_coordinate_of(std::uint32_t cell, int a, double x) const {
    const double k = std::floor((x - origin_[a]) * inverse_[a]);
    const double last = static_cast<double>(cells_[a] - 1);
    const double clamped = std::isnan(k) ? 0.0 : std::min(std::max(k, 0.0), last);
    return cell - coordinate(cell, a) * static_cast<std::uint32_t>(stride_[a]) +
           static_cast<std::uint32_t>(clamped) * static_cast<std::uint32_t>(stride_[a]);
}

template <int D>
double CellGrid<D>::lower_face(std::uint32_t cell, int a) const {
    const std::uint32_t k = coordinate(cell, a);
    if (k == 0) {
        return periodic_[a] ? origin_[a] : -std::numeric_limits<double>::infinity();
    }
    return origin_[a] + static_cast<double>(k) * size_[a];
}

template <int D>
double CellGrid<D>::upper_face(std::uint32_t cell, int a) const {
    const std::uint32_t k = coordinate(cell, a);
    if (k + 1 == cells_[a]) {
        return periodic_[a] ? upper_[a] : std::numeric_limits<double>::infinity();
    }
    return origin_[a] + static_cast<double>(k + 1) * size_[a];
}

template <int D>
int CellGrid<D>::move_across(std::uint32_t grain, int a, bool up) {
    const std::uint32_t from = cell_of_[grain];
    const std::uint32_t k = coordinate(from, a);
    std::int64_t to = static_cast<std::int64_t>(k) + (up ? 1 : -1);
    int period = 0;
    if (to < 0) {
        to += cells_[a];
        period = -1;
    } else if (to >= static_cast<std::int64_t>(cells_[a])) {
        to -= cells_[a];
        period = 1;
    }
    const std::size_t cell = from - k * stride_[a] + static_cast<std::size_t>(to) * stride_[a];
    remove(grain);
    insert(grain, static_cast<std::uint32_t>(cell));
    return period;
}

template class CellGrid<2>;
template class CellGrid<3>;

} // namespace grains::ed
