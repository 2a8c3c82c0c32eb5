#pragma once
// Frictional contact problems in the FCLib format (Acary, Brémond, Huber et al., the "Friction
// Contact Library", fclib 3; Debian libfclib-dev).
//
// Reading uses the HDF5 library directly and checks every size against the data on disk
// (libfclib's readers exit the process on a failed HDF5 call); writing uses libfclib.
//
// Local form  : U = W r + q, μ per contact (spacedim 2 or 3), W of size (spacedim·contacts)².
// Global form : M v = H r + f, U = Hᵀ v + w, μ; its local form is W = Hᵀ M⁻¹ H, q = Hᵀ M⁻¹ f + w,
//               computed here with a sparse Cholesky factorisation of M.
// Matrices may be triplets (nz ≥ 0), compressed columns (nz = −1) or rows (nz = −2). Triplet
// files written by Siconos store the column indices in p and the row indices in i, against the
// header's comment: the orientation of a non-square triplet matrix is taken from its index
// ranges when they decide it, and from FCLib's convention otherwise.
#include "solvers/cd/sparse_problem.hpp"

#include <filesystem>
#include <stdexcept>
#include <string>
#include <vector>

namespace grains::cd {

// The file is not an FCLib problem this reader can use (missing, not HDF5, not FCLib,
// inconsistent): bad input, exit 1 on the command line.
class FclibError : public std::invalid_argument {
  public:
    using std::invalid_argument::invalid_argument;
};

struct FclibProblem {
    int dimension = 3; // spacedim
    std::size_t contacts = 0;
    std::vector<MatrixEntry> W; // local W, (row, column, value)
    std::vector<double> q, mu;
    bool assembled_from_global = false; // the file had no local form
    std::string title, description;
};

// Reads the local form, or assembles it from the global form. Throws FclibError naming the file
// and what is wrong.
FclibProblem read_fclib(const std::filesystem::path& path);

// A global problem to write (dimension D): M (block diagonal, one (D + spin) block per free
// body), H (columns per contact), f, w, μ, as triplets.
struct FclibGlobal {
    int dimension = 3;
    int dofs = 0, rows_local = 0;
    std::vector<MatrixEntry> M, H; // M: dofs × dofs; H: dofs × rows_local
    std::vector<double> f, w, mu;
};

// Writes the local form, and the global form when given, into a new file; throws
// std::runtime_error if FCLib cannot.
void write_fclib(const std::filesystem::path& path, const FclibProblem& local,
                 const FclibGlobal* global, const std::string& title,
                 const std::string& description);

} // namespace grains::cd
