#include "solvers/cd/sparse_problem.hpp"

#include <algorithm>
#include <map>
#include <string>

namespace grains::cd {

template <int D>
SparseProblem<D>::SparseProblem(std::size_t contacts, const std::vector<MatrixEntry>& entries,
                                std::vector<double> q, std::vector<double> mu)
    : q_(std::move(q)), mu_(std::move(mu)) {
    if (q_.size() != D * contacts || mu_.size() != contacts) {
        throw std::invalid_argument(
            "frictional contact problem: q has " + std::to_string(q_.size()) + " entries and mu " +
            std::to_string(mu_.size()) + " for " + std::to_string(contacts) +
            " contacts of dimension " + std::to_string(D));
    }
    // Gather the entries by block, in (block row, block column) order.
    std::map<std::pair<std::uint32_t, std::uint32_t>, Block<D>> by_block;
    const int size = static_cast<int>(D * contacts);
    for (const MatrixEntry& e : entries) {
        if (e.row < 0 || e.row >= size || e.column < 0 || e.column >= size) {
            throw std::invalid_argument("frictional contact problem: entry (" +
                                        std::to_string(e.row) + ", " + std::to_string(e.column) +
                                        ") outside W of size " + std::to_string(size));
        }
        auto [it, fresh] = by_block.try_emplace({e.row / D, e.column / D}, Block<D>::Zero());
        it->second(e.row % D, e.column % D) += e.value;
    }
    row_start_.assign(contacts + 1, 0);
    diagonal_.assign(contacts, 0);
    for (const auto& [key, block] : by_block) {
        ++row_start_[key.first + 1];
    }
    for (std::size_t c = 0; c < contacts; ++c) {
        row_start_[c + 1] += row_start_[c];
    }
    std::vector<bool> has_diagonal(contacts, false);
    for (const auto& [key, block] : by_block) {
        if (key.first == key.second) {
            diagonal_[key.first] = static_cast<std::uint32_t>(column_.size());
            has_diagonal[key.first] = true;
        }
        column_.push_back(key.second);
        blocks_.push_back(block);
    }
    for (std::size_t c = 0; c < contacts; ++c) {
        if (!has_diagonal[c] || !(blocks_[diagonal_[c]](0, 0) > 0.0)) {
            throw std::invalid_argument("frictional contact problem: contact " + std::to_string(c) +
                                        " has no positive normal entry on the diagonal of W");
        }
    }
    inverses_.resize(contacts);
    for (std::size_t c = 0; c < contacts; ++c) {
        inverses_[c] = blocks_[diagonal_[c]].inverse();
    }
    state_.assign(contacts, Vec<D>::Zero());
    all_.resize(contacts);
    for (std::size_t c = 0; c < contacts; ++c) {
        all_[c] = static_cast<std::uint32_t>(c);
    }
}

template <int D>
Vec<D> SparseProblem<D>::velocity(std::uint32_t c) const {
    Vec<D> u = free_velocity(c);
    for (std::uint32_t k = row_start_[c]; k < row_start_[c + 1]; ++k) {
        u += blocks_[k] * state_[column_[k]];
    }
    return u;
}

template class SparseProblem<2>;
template class SparseProblem<3>;

} // namespace grains::cd
