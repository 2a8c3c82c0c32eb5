#pragma once
// A cell grid of grains for placing new ones without overlap (the scene generators,
// core/scene_generators.hpp): O(1) expected work per query at any solid fraction, since a
// grain can only touch grains of its own and the 3^D neighbouring cells when the cells are at
// least as wide as the largest diameter. Periodic axes of the box are wrapped (distances by
// the minimum image, which is the nearest of the images a grain may touch); walls present are
// half-spaces a grain must stay on the side of.
#include "core/boundary.hpp"
#include "core/space.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <vector>

namespace grains {

template <int D>
class PlacementGrid {
  public:
    // Grains are looked for around the region [lower, upper]: on periodic axes of the box the
    // grid spans the whole period, on the others the region widened by `reach` (≥ every
    // diameter inserted or queried), outside of which no grain can touch one inside.
    // `expected`: about how many grains the grid will hold.
    PlacementGrid(const Box<D>& box, const std::vector<Wall<D>>& walls, const Vec<D>& lower,
                  const Vec<D>& upper, double reach, std::size_t expected)
        : walls_(walls) {
        for (int a = 0; a < D; ++a) {
            periodic_[a] = box.defined && box.periodic[a];
            lower_[a] = periodic_[a] ? box.lower[a] : lower[a] - reach;
            length_[a] =
                periodic_[a] ? box.upper[a] - box.lower[a] : upper[a] - lower[a] + 2 * reach;
            count_[a] = static_cast<std::int64_t>(
                std::clamp(std::floor(length_[a] / reach), 1.0, double(std::int64_t{1} << 40)));
        }
        // Cells at least `reach` wide, halved in number along their longest axis until there
        // are at most about 2 `expected` + 16 of them: memory and set-up stay O(n).
        const double budget = 2.0 * static_cast<double>(expected) + 16.0;
        while (true) {
            double cells = 1.0;
            int widest = 0;
            for (int a = 0; a < D; ++a) {
                cells *= static_cast<double>(count_[a]);
                widest = count_[a] > count_[widest] ? a : widest;
            }
            if (cells <= budget || count_[widest] == 1) {
                break;
            }
            count_[widest] = (count_[widest] + 1) / 2;
        }
        std::size_t cells = 1;
        for (int a = 0; a < D; ++a) {
            cell_width_[a] = length_[a] / static_cast<double>(count_[a]);
            cells *= static_cast<std::size_t>(count_[a]);
        }
        head_.assign(cells, -1);
    }

    // Adds a grain; one beyond the grid on a non-periodic axis cannot touch the region's grains
    // and is left out.
    void insert(const Vec<D>& x, double diameter) {
        std::array<std::int64_t, D> c;
        if (!cell_of(x, c)) {
            return;
        }
        const std::size_t k = flat(c);
        position_.push_back(x);
        diameter_.push_back(diameter);
        next_.push_back(head_[k]);
        head_[k] = static_cast<std::int64_t>(position_.size()) - 1;
    }

    // Whether a grain of this diameter at x would overlap a grain of the grid or a wall by more
    // than `tolerance` × the smaller diameter (0: any interpenetration; grains placed exactly in
    // contact are accepted with a tolerance of round-off size, core/initial_overlaps.hpp).
    bool overlaps(const Vec<D>& x, double diameter, double tolerance) const {
        for (const Wall<D>& wall : walls_) {
            if ((x - wall.point).dot(wall.normal) < 0.5 * diameter * (1.0 - 2.0 * tolerance)) {
                return true;
            }
        }
        std::array<std::int64_t, D> c;
        cell_of(x, c);
        std::array<std::array<std::int64_t, 3>, D> near{};
        std::array<int, D> near_count{};
        for (int a = 0; a < D; ++a) {
            if (periodic_[a] && count_[a] < 3) {
                for (std::int64_t k = 0; k < count_[a]; ++k) {
                    near[a][near_count[a]++] = k;
                }
                continue;
            }
            for (std::int64_t k = c[a] - 1; k <= c[a] + 1; ++k) {
                if (periodic_[a]) {
                    near[a][near_count[a]++] = (k + count_[a]) % count_[a];
                } else if (k >= 0 && k < count_[a]) {
                    near[a][near_count[a]++] = k;
                }
            }
        }
        std::array<int, D> at{};
        while (true) {
            std::array<std::int64_t, D> cell;
            for (int a = 0; a < D; ++a) {
                cell[a] = near[a][at[a]];
            }
            for (std::int64_t j = head_[flat(cell)]; j >= 0; j = next_[j]) {
                if (touches(x, diameter, j, tolerance)) {
                    return true;
                }
            }
            int a = 0;
            while (a < D && ++at[a] == near_count[a]) {
                at[a] = 0;
                ++a;
            }
            if (a == D) {
                return false;
            }
        }
    }

  private:
    bool touches(const Vec<D>& x, double diameter, std::int64_t j, double tolerance) const {
        Vec<D> dx = position_[j] - x;
        for (int a = 0; a < D; ++a) {
            if (periodic_[a]) {
                dx[a] -= length_[a] * std::round(dx[a] / length_[a]);
            }
        }
        const double contact =
            0.5 * (diameter + diameter_[j]) - tolerance * std::min(diameter, diameter_[j]);
        return dx.squaredNorm() < contact * contact;
    }

    bool cell_of(const Vec<D>& x, std::array<std::int64_t, D>& c) const {
        bool inside = true;
        for (int a = 0; a < D; ++a) {
            const double u = std::floor((x[a] - lower_[a]) / cell_width_[a]);
            if (periodic_[a]) {
                const double n = static_cast<double>(count_[a]);
                c[a] = static_cast<std::int64_t>(u - n * std::floor(u / n));
                c[a] = std::clamp<std::int64_t>(c[a], 0, count_[a] - 1);
                continue;
            }
            if (!(u >= 0.0 && u < static_cast<double>(count_[a]))) {
                inside = false;
            }
            c[a] =
                static_cast<std::int64_t>(std::clamp(u, 0.0, static_cast<double>(count_[a] - 1)));
        }
        return inside;
    }

    std::size_t flat(const std::array<std::int64_t, D>& c) const {
        std::size_t k = 0;
        for (int a = D - 1; a >= 0; --a) {
            k = k * static_cast<std::size_t>(count_[a]) + static_cast<std::size_t>(c[a]);
        }
        return k;
    }

    const std::vector<Wall<D>>& walls_;
    std::array<bool, D> periodic_{};
    Vec<D> lower_ = Vec<D>::Zero();
    Vec<D> length_ = Vec<D>::Zero();
    Vec<D> cell_width_ = Vec<D>::Zero();
    std::array<std::int64_t, D> count_{};
    std::vector<std::int64_t> head_;
    std::vector<std::int64_t> next_;
    std::vector<Vec<D>> position_;
    std::vector<double> diameter_;
};

// The part of a region where the centre of a new grain may still go, as sub-cells of side
// below half the smallest exclusion radius: a sub-cell is closed once it lies entirely within
// (d_i + d_min)/2 of a grain i (its 2^D corners do: a ball is convex), since no grain of the
// diameters still to come (d ≥ d_min) can be centred there. Drawing a cell uniformly among
// the open ones, then a point uniformly in it, is a uniform draw over the open part, which
// holds all the room left: random sequential addition keeps its statistics while the tries
// stop falling on covered ground, and the assembly knows when no room is left at all
// (no open cell), the saturated state RSA tends to.
template <int D>
class OpenCells {
  public:
    // On `wrap` axes the region is a whole period. `margin`: cells within it of a face of a
    // non-wrap axis are closed at once (no centre of a grain of diameter ≥ 2 margin goes there).
    // More than `max_cells` cells: unusable, the caller draws over the whole region.
    OpenCells(const Vec<D>& lower, const Vec<D>& upper, const std::array<bool, D>& wrap,
              double width, double margin, double max_cells)
        : lower_(lower), wrap_(wrap) {
        double cells = 1.0;
        for (int a = 0; a < D; ++a) {
            const double k = std::max(1.0, std::ceil((upper[a] - lower[a]) / width));
            cells *= k;
            count_[a] = static_cast<std::int64_t>(std::min(k, max_cells + 1.0));
            width_[a] = (upper[a] - lower[a]) / static_cast<double>(count_[a]);
        }
        if (!(cells <= max_cells)) {
            return;
        }
        usable_ = true;
        slot_.assign(static_cast<std::size_t>(cells), -1);
        std::array<std::int64_t, D> i{};
        for (std::size_t k = 0; k < slot_.size(); ++k) {
            bool inside = true;
            for (int a = 0; a < D; ++a) {
                const double low = lower[a] + static_cast<double>(i[a]) * width_[a];
                inside =
                    inside &&
                    (wrap_[a] || (low + width_[a] > lower[a] + margin && low < upper[a] - margin));
            }
            if (inside) {
                slot_[k] = static_cast<std::int64_t>(open_.size());
                open_.push_back(k);
            }
            for (int a = 0; a < D && ++i[a] == count_[a]; ++a) {
                i[a] = 0;
            }
        }
    }

    bool usable() const { return usable_; }
    std::size_t open() const { return open_.size(); }

    // A point uniform over the open cells, from uniforms in [0, 1) (at least one cell open).
    template <class Uniform>
    Vec<D> draw(Uniform&& uniform) const {
        const auto pick = static_cast<std::size_t>(uniform() * static_cast<double>(open_.size()));
        std::size_t k = open_[std::min(pick, open_.size() - 1)];
        Vec<D> x;
        for (int a = 0; a < D; ++a) {
            const auto i = static_cast<double>(k % static_cast<std::size_t>(count_[a]));
            k /= static_cast<std::size_t>(count_[a]);
            x[a] = lower_[a] + (i + uniform()) * width_[a];
        }
        return x;
    }

    // Closes the open cells lying entirely within `radius` of `centre` (any image on wrap axes).
    void cover(const Vec<D>& centre, double radius) {
        if (!usable_) {
            return;
        }
        std::array<std::int64_t, D> from{}, to{};
        for (int a = 0; a < D; ++a) {
            // Clamped as doubles: a grain far outside the region must not overflow the index.
            const double n = static_cast<double>(count_[a]);
            double low = std::floor((centre[a] - radius - lower_[a]) / width_[a]);
            double high = std::floor((centre[a] + radius - lower_[a]) / width_[a]);
            low = std::clamp(low, wrap_[a] ? -2.0 * n : 0.0, 2.0 * n);
            high = std::clamp(high, -2.0 * n, wrap_[a] ? 2.0 * n : n - 1.0);
            if (!(low <= high)) {
                return;
            }
            from[a] = static_cast<std::int64_t>(low);
            to[a] = static_cast<std::int64_t>(high);
        }
        std::array<std::int64_t, D> j = from;
        while (true) {
            close_if_covered(j, centre, radius);
            int a = 0;
            for (; a < D; ++a) {
                if (++j[a] <= to[a]) {
                    break;
                }
                j[a] = from[a];
            }
            if (a == D) {
                return;
            }
        }
    }

  private:
    // Cell j (unwrapped indices: its corners are where the centre's image sees them).
    void close_if_covered(const std::array<std::int64_t, D>& j, const Vec<D>& centre,
                          double radius) {
        std::size_t k = 0;
        for (int a = D - 1; a >= 0; --a) {
            const std::int64_t i = ((j[a] % count_[a]) + count_[a]) % count_[a];
            k = k * static_cast<std::size_t>(count_[a]) + static_cast<std::size_t>(i);
        }
        if (slot_[k] < 0) {
            return;
        }
        for (int corner = 0; corner < (1 << D); ++corner) {
            double r2 = 0.0;
            for (int a = 0; a < D; ++a) {
                const double edge = static_cast<double>(j[a] + ((corner >> a) & 1));
                const double dx = lower_[a] + edge * width_[a] - centre[a];
                r2 += dx * dx;
            }
            if (!(r2 < radius * radius)) {
                return;
            }
        }
        // Swap-remove k from the open list.
        const std::size_t last = open_.back();
        open_[static_cast<std::size_t>(slot_[k])] = last;
        slot_[last] = slot_[k];
        open_.pop_back();
        slot_[k] = -1;
    }

    Vec<D> lower_;
    std::array<bool, D> wrap_;
    std::array<std::int64_t, D> count_{};
    Vec<D> width_ = Vec<D>::Zero();
    bool usable_ = false;
    std::vector<std::int64_t> slot_; // (cells) position in open_, or −1: closed
    std::vector<std::size_t> open_;
};

} // namespace grains
