#include "solvers/cd/fclib_io.hpp"

#include <Eigen/SparseCholesky>
#include <Eigen/SparseCore>
#include <hdf5.h>
// fclib.h declares a C library without the C++ guards.
extern "C" {
#include <fclib.h>
}

#include <algorithm>
#include <memory>
#include <stdexcept>

namespace grains::cd {

namespace {

[[noreturn]] void bad(const std::filesystem::path& path, const std::string& what) {
    throw FclibError(path.string() + ": " + what);
}

[[noreturn]] void cannot_write(const std::filesystem::path& path, const std::string& what) {
    throw std::runtime_error(path.string() + ": " + what);
}

// Silences HDF5's error printing while FCLib and this file probe a file.
class QuietHdf5 {
  public:
    QuietHdf5() {
        H5Eget_auto2(H5E_DEFAULT, &function_, &data_);
        H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
    }
    ~QuietHdf5() { H5Eset_auto2(H5E_DEFAULT, function_, data_); }
    QuietHdf5(const QuietHdf5&) = delete;
    QuietHdf5& operator=(const QuietHdf5&) = delete;

  private:
    H5E_auto2_t function_ = nullptr;
    void* data_ = nullptr;
};

struct Groups {
    bool local = false, global = false;
};

Groups probe(const std::filesystem::path& path) {
    if (!std::filesystem::exists(path)) {
        bad(path, "no such file");
    }
    const QuietHdf5 quiet;
    const hid_t file = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
    if (file < 0) {
        bad(path, "not an HDF5 file");
    }
    Groups g;
    g.local = H5Lexists(file, "/fclib_local", H5P_DEFAULT) > 0;
    g.global = H5Lexists(file, "/fclib_global", H5P_DEFAULT) > 0;
    H5Fclose(file);
    return g;
}

std::vector<MatrixEntry> entries_of(const fclib_matrix* a, const std::filesystem::path& path,
                                    const char* name) {
    if (a == nullptr) {
        bad(path, std::string("matrix ") + name + " is missing");
    }
    std::vector<MatrixEntry> e;
    if (a->nz >= 0) {
        // Triplets: FCLib says p = rows, i = columns; Siconos writes them the other way round.
        int max_p = -1, max_i = -1;
        for (int k = 0; k < a->nz; ++k) {
            max_p = std::max(max_p, a->p[k]);
            max_i = std::max(max_i, a->i[k]);
        }
        const bool as_documented = max_p < a->m && max_i < a->n;
        const bool swapped = max_i < a->m && max_p < a->n;
        if (!as_documented && !swapped) {
            bad(path, std::string("matrix ") + name + " has indices outside its " +
                          std::to_string(a->m) + " × " + std::to_string(a->n) + " shape");
        }
        const bool rows_in_p = as_documented;
        for (int k = 0; k < a->nz; ++k) {
            e.push_back(rows_in_p ? MatrixEntry{a->p[k], a->i[k], a->x[k]}
                                  : MatrixEntry{a->i[k], a->p[k], a->x[k]});
        }
    } else if (a->nz == -1) { // compressed columns
        for (int j = 0; j < a->n; ++j) {
            for (int k = a->p[j]; k < a->p[j + 1]; ++k) {
                e.push_back({a->i[k], j, a->x[k]});
            }
        }
    } else if (a->nz == -2) { // compressed rows
        for (int r = 0; r < a->m; ++r) {
            for (int k = a->p[r]; k < a->p[r + 1]; ++k) {
                e.push_back({r, a->i[k], a->x[k]});
            }
        }
    } else {
        bad(path, std::string("matrix ") + name +
                      " has an unknown storage (nz = " + std::to_string(a->nz) + ")");
    }
    return e;
}

Eigen::SparseMatrix<double> sparse_of(const std::vector<MatrixEntry>& entries, int rows,
                                      int columns) {
    std::vector<Eigen::Triplet<double>> t;
    t.reserve(entries.size());
    for (const MatrixEntry& e : entries) {
        t.emplace_back(e.row, e.column, e.value);
    }
    Eigen::SparseMatrix<double> a(rows, columns);
    a.setFromTriplets(t.begin(), t.end());
    return a;
}

void info_of(const fclib_info* info, FclibProblem& out) {
    if (info != nullptr) {
        out.title = info->title ? info->title : "";
        out.description = info->description ? info->description : "";
    }
}

} // namespace

FclibProblem read_fclib(const std::filesystem::path& path) {
    const Groups groups = probe(path);
    FclibProblem out;
    const QuietHdf5 quiet;
    if (groups.local) {
        std::unique_ptr<fclib_local, void (*)(fclib_local*)> p(fclib_read_local(path.c_str()),
                                                               fclib_delete_local);
        if (!p) {
            bad(path, "FCLib could not read the local problem");
        }
        out.dimension = p->spacedim;
        const int rows = p->W->m;
        if ((out.dimension != 2 && out.dimension != 3) || rows % out.dimension != 0 ||
            p->W->n != rows) {
            bad(path, "inconsistent local problem (spacedim " + std::to_string(out.dimension) +
                          ", W " + std::to_string(p->W->m) + " × " + std::to_string(p->W->n) + ")");
        }
        out.contacts = static_cast<std::size_t>(rows / out.dimension);
        out.W = entries_of(p->W, path, "W");
        out.q.assign(p->q, p->q + rows);
        out.mu.assign(p->mu, p->mu + out.contacts);
        info_of(p->info, out);
        return out;
    }
    if (!groups.global) {
        bad(path, "neither /fclib_local nor /fclib_global: not an FCLib problem");
    }
    std::unique_ptr<fclib_global, void (*)(fclib_global*)> g(fclib_read_global(path.c_str()),
                                                             fclib_delete_global);
    if (!g) {
        bad(path, "FCLib could not read the global problem");
    }
    out.dimension = g->spacedim;
    out.assembled_from_global = true;
    const int dofs = g->M->m;
    const int rows = g->H->n;
    if ((out.dimension != 2 && out.dimension != 3) || rows % out.dimension != 0 ||
        g->M->n != dofs || g->H->m != dofs) {
        bad(path, "inconsistent global problem (M " + std::to_string(g->M->m) + " × " +
                      std::to_string(g->M->n) + ", H " + std::to_string(g->H->m) + " × " +
                      std::to_string(g->H->n) + ")");
    }
    if (g->G != nullptr && g->G->n > 0) {
        bad(path, "global problems with equality constraints (G) are not supported");
    }
    out.contacts = static_cast<std::size_t>(rows / out.dimension);
    const Eigen::SparseMatrix<double> M = sparse_of(entries_of(g->M, path, "M"), dofs, dofs);
    const Eigen::SparseMatrix<double> H = sparse_of(entries_of(g->H, path, "H"), dofs, rows);
    const Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> ldlt(M);
    if (ldlt.info() != Eigen::Success) {
        bad(path, "M is not symmetric positive definite (sparse Cholesky failed)");
    }
    // W = Hᵀ M⁻¹ H and q = Hᵀ M⁻¹ f + w, sparse throughout: M⁻¹ H and W keep the sparsity of
    // H (a contact touches two bodies), where dense products would cost dofs · rows² (14 GFlop
    // and 100 MB for the 356 contacts and 2000 bodies of Spheres-i099). Eigen's sparse products
    // are serial, each entry summed in one fixed order: W is the same with 1 or 2 threads.
    const Eigen::SparseMatrix<double> MinvH = ldlt.solve(H);
    const Eigen::SparseMatrix<double> W = H.transpose() * MinvH;
    const Eigen::VectorXd f = Eigen::Map<const Eigen::VectorXd>(g->f, dofs);
    const Eigen::VectorXd w = Eigen::Map<const Eigen::VectorXd>(g->w, rows);
    const Eigen::VectorXd q = H.transpose() * ldlt.solve(f) + w;
    for (int c = 0; c < W.outerSize(); ++c) {
        for (Eigen::SparseMatrix<double>::InnerIterator it(W, c); it; ++it) {
            if (it.value() != 0.0) {
                out.W.push_back(
                    {static_cast<int>(it.row()), static_cast<int>(it.col()), it.value()});
            }
        }
    }
    out.q.assign(q.data(), q.data() + rows);
    out.mu.assign(g->mu, g->mu + out.contacts);
    info_of(g->info, out);
    return out;
}

namespace {

// A CSR fclib_matrix over vectors that outlive the write.
struct CsrMatrix {
    std::vector<int> p, i;
    std::vector<double> x;
    fclib_matrix m{};

    CsrMatrix(const std::vector<MatrixEntry>& entries, int rows, int columns) {
        const Eigen::SparseMatrix<double, Eigen::RowMajor> a = sparse_of(entries, rows, columns);
        p.assign(a.outerIndexPtr(), a.outerIndexPtr() + rows + 1);
        i.assign(a.innerIndexPtr(), a.innerIndexPtr() + a.nonZeros());
        x.assign(a.valuePtr(), a.valuePtr() + a.nonZeros());
        m.nzmax = static_cast<int>(a.nonZeros());
        m.m = rows;
        m.n = columns;
        m.p = p.data();
        m.i = i.data();
        m.x = x.data();
        m.nz = -2;
        m.info = nullptr;
    }
};

} // namespace

void write_fclib(const std::filesystem::path& path, const FclibProblem& local,
                 const FclibGlobal* global, const std::string& title,
                 const std::string& description) {
    std::filesystem::remove(path);
    std::string t = title, d = description, math = "";
    fclib_info info{t.data(), d.data(), math.data()};
    const int rows = static_cast<int>(local.dimension * local.contacts);
    CsrMatrix W(local.W, rows, rows);
    std::vector<double> q = local.q, mu = local.mu;
    fclib_local problem{};
    problem.W = &W.m;
    problem.V = nullptr;
    problem.R = nullptr;
    problem.mu = mu.data();
    problem.q = q.data();
    problem.s = nullptr;
    problem.spacedim = local.dimension;
    problem.info = &info;
    const QuietHdf5 quiet;
    if (!fclib_write_local(&problem, path.c_str())) {
        cannot_write(path, "FCLib could not write the local problem");
    }
    if (global != nullptr) {
        CsrMatrix M(global->M, global->dofs, global->dofs);
        CsrMatrix H(global->H, global->dofs, global->rows_local);
        std::vector<double> f = global->f, w = global->w, gmu = global->mu;
        fclib_global g{};
        g.M = &M.m;
        g.H = &H.m;
        g.G = nullptr;
        g.mu = gmu.data();
        g.f = f.data();
        g.b = nullptr;
        g.w = w.data();
        g.spacedim = global->dimension;
        g.info = &info;
        if (!fclib_write_global(&g, path.c_str())) {
            cannot_write(path, "FCLib could not write the global problem");
        }
    }
}

} // namespace grains::cd
