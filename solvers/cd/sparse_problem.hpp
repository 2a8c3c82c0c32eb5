#pragma once
// A frictional contact problem with an explicit Delassus operator, U = W r + q (solver.hpp's
// Problem interface): the local form of an FCLib problem (fclib_io.hpp), or a cd step dumped to
// it. W is stored by D × D blocks in compressed rows (block CSR); the state is the current r,
// kept by apply(), so that velocity(c) = q_c + Σ_k W_ck r_k is one block row.
#include "solvers/cd/coulomb_local.hpp"

#include <cstdint>
#include <span>
#include <stdexcept>
#include <vector>

namespace grains::cd {

// One entry of a sparse matrix given as triplets.
struct MatrixEntry {
    int row, column;
    double value;
};

template <int D>
class SparseProblem {
  public:
    // Entries of W in any order, duplicates summed; q (D per contact) and μ per contact.
    SparseProblem(std::size_t contacts, const std::vector<MatrixEntry>& entries,
                  std::vector<double> q, std::vector<double> mu);

    std::size_t size() const { return mu_.size(); }
    const Block<D>& block(std::uint32_t c) const { return blocks_[diagonal_[c]]; }
    const Block<D>& block_inverse(std::uint32_t c) const { return inverses_[c]; }
    double friction(std::uint32_t c) const { return mu_[c]; }
    Vec<D> velocity(std::uint32_t c) const;
    void apply(std::uint32_t c, const Vec<D>& dr) { state_[c] += dr; }
    Vec<D> free_velocity(std::uint32_t c) const { return Eigen::Map<const Vec<D>>(&q_[D * c]); }
    Vec<D> gain(std::uint32_t) const { return Vec<D>::Ones(); }
    double roundoff(std::uint32_t) const { return 0.0; } // W r + q: relative rule (solver.hpp)
    void reset(std::span<const std::uint32_t> contacts) {
        for (const std::uint32_t c : contacts) {
            state_[c].setZero();
        }
    }

    // The listed contacts in ascending order (the whole problem is one sub-problem).
    const std::vector<std::uint32_t>& contacts() const { return all_; }
    std::size_t block_count() const { return blocks_.size(); }

  private:
    std::vector<std::uint32_t> row_start_; // (contacts + 1)
    std::vector<std::uint32_t> column_;    // (blocks)
    std::vector<Block<D>> blocks_;         // (blocks)
    std::vector<std::uint32_t> diagonal_;  // (contacts) position of W_cc in blocks_
    std::vector<Block<D>> inverses_;       // (contacts) W_cc⁻¹
    std::vector<double> q_;                // (D × contacts)
    std::vector<double> mu_;               // (contacts)
    std::vector<Vec<D>> state_;            // (contacts) current r
    std::vector<std::uint32_t> all_;
};

extern template class SparseProblem<2>;
extern template class SparseProblem<3>;

} // namespace grains::cd
