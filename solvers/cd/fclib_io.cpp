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
#include <type_traits>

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

// An HDF5 object handle closed on scope exit.
class Id {
  public:
    Id(hid_t id, herr_t (*closer)(hid_t)) : id_(id), closer_(closer) {}
    ~Id() {
        if (id_ >= 0) {
            closer_(id_);
        }
    }
    Id(const Id&) = delete;
    Id& operator=(const Id&) = delete;
    Id(Id&& other) noexcept : id_(other.id_), closer_(other.closer_) {
        other.id_ = H5I_INVALID_HID;
    }
    Id& operator=(Id&&) = delete;
    hid_t get() const { return id_; }
    bool valid() const { return id_ >= 0; }

  private:
    hid_t id_;
    herr_t (*closer_)(hid_t);
};

bool exists(hid_t parent, const char* name) {
    return H5Lexists(parent, name, H5P_DEFAULT) > 0;
}

Id open_group(const std::filesystem::path& path, hid_t parent, const std::string& where,
              const char* name) {
    Id group(exists(parent, name) ? H5Gopen2(parent, name, H5P_DEFAULT) : H5I_INVALID_HID,
             H5Gclose);
    if (!group.valid()) {
        bad(path, "no group " + where + "/" + name);
    }
    return group;
}

// The elements of a numeric dataset, at least `minimum` of them. Its storage on disk must hold
// them all: a dataset's declared size alone (unallocated, or compressed) could ask for any
// amount of memory, whereas the file's size bounds what is read.
template <class T>
std::vector<T> read_numbers(const std::filesystem::path& path, hid_t group,
                            const std::string& where, const char* name, std::size_t minimum) {
    const std::string what = where + "/" + name;
    Id dataset(exists(group, name) ? H5Dopen2(group, name, H5P_DEFAULT) : H5I_INVALID_HID,
               H5Dclose);
    if (!dataset.valid()) {
        bad(path, "no dataset " + what);
    }
    const Id type(H5Dget_type(dataset.get()), H5Tclose);
    const H5T_class_t type_class = type.valid() ? H5Tget_class(type.get()) : H5T_NO_CLASS;
    if (type_class != H5T_INTEGER && type_class != H5T_FLOAT) {
        bad(path, "dataset " + what + " is not numeric");
    }
    const Id space(H5Dget_space(dataset.get()), H5Sclose);
    const hssize_t count = space.valid() ? H5Sget_simple_extent_npoints(space.get()) : -1;
    if (count < 0 || static_cast<std::size_t>(count) < minimum) {
        bad(path, "dataset " + what + " holds " + std::to_string(count) + " values, " +
                      std::to_string(minimum) + " expected");
    }
    const std::size_t element = H5Tget_size(type.get());
    const std::size_t n = static_cast<std::size_t>(count);
    if (element == 0 || H5Dget_storage_size(dataset.get()) < n * element) {
        bad(path, "dataset " + what + " has less data on disk than its " + std::to_string(n) +
                      " values (compressed or unwritten datasets are not read)");
    }
    std::vector<T> values(n);
    const hid_t memory = std::is_same_v<T, int> ? H5T_NATIVE_INT : H5T_NATIVE_DOUBLE;
    if (n > 0 && H5Dread(dataset.get(), memory, H5S_ALL, H5S_ALL, H5P_DEFAULT, values.data()) < 0) {
        bad(path, "cannot read dataset " + what);
    }
    return values;
}

int read_int(const std::filesystem::path& path, hid_t group, const std::string& where,
             const char* name) {
    return read_numbers<int>(path, group, where, name, 1)[0];
}

// A fixed- or variable-length string dataset; empty when absent or unreadable (the title and
// description are for the report only).
std::string read_text(hid_t group, const char* name) {
    if (!exists(group, name)) {
        return {};
    }
    const Id dataset(H5Dopen2(group, name, H5P_DEFAULT), H5Dclose);
    const Id type(dataset.valid() ? H5Dget_type(dataset.get()) : H5I_INVALID_HID, H5Tclose);
    const Id space(dataset.valid() ? H5Dget_space(dataset.get()) : H5I_INVALID_HID, H5Sclose);
    if (!type.valid() || !space.valid() || H5Tget_class(type.get()) != H5T_STRING ||
        H5Sget_simple_extent_npoints(space.get()) != 1) {
        return {};
    }
    if (H5Tis_variable_str(type.get()) > 0) {
        const Id memory(H5Tcopy(H5T_C_S1), H5Tclose);
        char* text = nullptr;
        if (!memory.valid() || H5Tset_size(memory.get(), H5T_VARIABLE) < 0 ||
            H5Dread(dataset.get(), memory.get(), H5S_ALL, H5S_ALL, H5P_DEFAULT, &text) < 0) {
            return {};
        }
        std::string out = text != nullptr ? text : "";
        H5free_memory(text);
        return out;
    }
    const std::size_t size = H5Tget_size(type.get());
    if (size == 0 || H5Dget_storage_size(dataset.get()) < size) {
        return {};
    }
    const Id memory(H5Tcopy(H5T_C_S1), H5Tclose);
    std::string out(size, '\0');
    if (!memory.valid() || H5Tset_size(memory.get(), size) < 0 ||
        H5Dread(dataset.get(), memory.get(), H5S_ALL, H5S_ALL, H5P_DEFAULT, out.data()) < 0) {
        return {};
    }
    out.resize(std::min(out.size(), out.find('\0')));
    return out;
}

// A sparse matrix group (m, n, nz, nzmax, p, i, x), every index checked against the shape.
struct Matrix {
    int m = 0, n = 0;
    std::vector<MatrixEntry> entries;
};

Matrix read_matrix(const std::filesystem::path& path, hid_t parent, const std::string& where,
                   const char* name) {
    const std::string at = where + "/" + name;
    const Id group = open_group(path, parent, where, name);
    Matrix a;
    a.m = read_int(path, group.get(), at, "m");
    a.n = read_int(path, group.get(), at, "n");
    const int nz = read_int(path, group.get(), at, "nz");
    if (a.m < 0 || a.n < 0) {
        bad(path, "matrix " + at + " has a negative size (" + std::to_string(a.m) + " × " +
                      std::to_string(a.n) + ")");
    }
    auto index_error = [&] {
        bad(path, "matrix " + at + " has indices outside its " + std::to_string(a.m) + " × " +
                      std::to_string(a.n) + " shape");
    };
    if (nz >= 0) {
        // Triplets: FCLib says p = rows, i = columns; Siconos writes them the other way round.
        const auto count = static_cast<std::size_t>(nz);
        const std::vector<int> p = read_numbers<int>(path, group.get(), at, "p", count);
        const std::vector<int> i = read_numbers<int>(path, group.get(), at, "i", count);
        const std::vector<double> x = read_numbers<double>(path, group.get(), at, "x", count);
        int max_p = -1, max_i = -1;
        for (std::size_t k = 0; k < count; ++k) {
            if (p[k] < 0 || i[k] < 0) {
                index_error();
            }
            max_p = std::max(max_p, p[k]);
            max_i = std::max(max_i, i[k]);
        }
        const bool as_documented = max_p < a.m && max_i < a.n;
        const bool swapped = max_i < a.m && max_p < a.n;
        if (!as_documented && !swapped) {
            index_error();
        }
        a.entries.reserve(count);
        for (std::size_t k = 0; k < count; ++k) {
            a.entries.push_back(as_documented ? MatrixEntry{p[k], i[k], x[k]}
                                              : MatrixEntry{i[k], p[k], x[k]});
        }
    } else if (nz == -1 || nz == -2) {
        // Compressed columns (-1) or rows (-2): p has one more entry than columns (rows).
        const bool columns = nz == -1;
        const int outer = columns ? a.n : a.m;
        const int inner = columns ? a.m : a.n;
        const std::vector<int> p =
            read_numbers<int>(path, group.get(), at, "p", static_cast<std::size_t>(outer) + 1);
        const std::vector<int> i = read_numbers<int>(path, group.get(), at, "i", 0);
        const std::vector<double> x = read_numbers<double>(path, group.get(), at, "x", 0);
        const std::size_t stored = std::min(i.size(), x.size());
        for (int o = 0; o < outer; ++o) {
            if (p[o] < 0 || p[o] > p[o + 1] || static_cast<std::size_t>(p[o + 1]) > stored) {
                bad(path, "matrix " + at + " has inconsistent column or row starts (p)");
            }
        }
        for (int o = 0; o < outer; ++o) {
            for (int k = p[o]; k < p[o + 1]; ++k) {
                if (i[k] < 0 || i[k] >= inner) {
                    index_error();
                }
                a.entries.push_back(columns ? MatrixEntry{i[k], o, x[k]}
                                            : MatrixEntry{o, i[k], x[k]});
            }
        }
    } else {
        bad(path, "matrix " + at + " has an unknown storage (nz = " + std::to_string(nz) + ")");
    }
    return a;
}

int read_spacedim(const std::filesystem::path& path, hid_t group, const std::string& where) {
    const int dimension = read_int(path, group, where, "spacedim");
    if (dimension != 2 && dimension != 3) {
        bad(path, where + "/spacedim is " + std::to_string(dimension) + ", not 2 or 3");
    }
    return dimension;
}

void read_info(hid_t problem, FclibProblem& out) {
    if (exists(problem, "info")) {
        const Id info(H5Gopen2(problem, "info", H5P_DEFAULT), H5Gclose);
        if (info.valid()) {
            out.title = read_text(info.get(), "title");
            out.description = read_text(info.get(), "description");
        }
    }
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

void read_local(const std::filesystem::path& path, hid_t file, FclibProblem& out) {
    const std::string where = "/fclib_local";
    const Id problem = open_group(path, file, "", "fclib_local");
    out.dimension = read_spacedim(path, problem.get(), where);
    Matrix W = read_matrix(path, problem.get(), where, "W");
    if (W.m != W.n || W.m % out.dimension != 0) {
        bad(path, "inconsistent local problem (spacedim " + std::to_string(out.dimension) + ", W " +
                      std::to_string(W.m) + " × " + std::to_string(W.n) + ")");
    }
    const auto rows = static_cast<std::size_t>(W.m);
    out.contacts = rows / static_cast<std::size_t>(out.dimension);
    const Id vectors = open_group(path, problem.get(), where, "vectors");
    std::vector<double> q =
        read_numbers<double>(path, vectors.get(), where + "/vectors", "q", rows);
    std::vector<double> mu =
        read_numbers<double>(path, vectors.get(), where + "/vectors", "mu", out.contacts);
    out.W = std::move(W.entries);
    out.q.assign(q.begin(), q.begin() + static_cast<std::ptrdiff_t>(rows));
    out.mu.assign(mu.begin(), mu.begin() + static_cast<std::ptrdiff_t>(out.contacts));
    read_info(problem.get(), out);
}

void read_global(const std::filesystem::path& path, hid_t file, FclibProblem& out) {
    const std::string where = "/fclib_global";
    const Id problem = open_group(path, file, "", "fclib_global");
    out.dimension = read_spacedim(path, problem.get(), where);
    out.assembled_from_global = true;
    const Matrix Mm = read_matrix(path, problem.get(), where, "M");
    const Matrix Hm = read_matrix(path, problem.get(), where, "H");
    const int dofs = Mm.m;
    const int rows = Hm.n;
    if (rows % out.dimension != 0 || Mm.n != dofs || Hm.m != dofs) {
        bad(path, "inconsistent global problem (M " + std::to_string(Mm.m) + " × " +
                      std::to_string(Mm.n) + ", H " + std::to_string(Hm.m) + " × " +
                      std::to_string(Hm.n) + ")");
    }
    if (exists(problem.get(), "G") && read_matrix(path, problem.get(), where, "G").n > 0) {
        bad(path, "global problems with equality constraints (G) are not supported");
    }
    out.contacts = static_cast<std::size_t>(rows / out.dimension);
    const Id vectors = open_group(path, problem.get(), where, "vectors");
    const std::string at = where + "/vectors";
    const std::vector<double> f_values =
        read_numbers<double>(path, vectors.get(), at, "f", static_cast<std::size_t>(dofs));
    const std::vector<double> w_values =
        read_numbers<double>(path, vectors.get(), at, "w", static_cast<std::size_t>(rows));
    const std::vector<double> mu =
        read_numbers<double>(path, vectors.get(), at, "mu", out.contacts);

    const Eigen::SparseMatrix<double> M = sparse_of(Mm.entries, dofs, dofs);
    const Eigen::SparseMatrix<double> H = sparse_of(Hm.entries, dofs, rows);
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
    const Eigen::VectorXd f = Eigen::Map<const Eigen::VectorXd>(f_values.data(), dofs);
    const Eigen::VectorXd w = Eigen::Map<const Eigen::VectorXd>(w_values.data(), rows);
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
    out.mu.assign(mu.begin(), mu.begin() + static_cast<std::ptrdiff_t>(out.contacts));
    read_info(problem.get(), out);
}

} // namespace

// Read with the HDF5 library, not libfclib: libfclib's readers call exit(1) on any failing
// HDF5 call (a missing dataset ends `grains solve` with its own message) and read datasets into
// buffers sized from the file's m, n, nz and nzmax, so a file whose datasets disagree with them
// overflows the heap. Here every size is checked against the data on disk.
FclibProblem read_fclib(const std::filesystem::path& path) {
    if (!std::filesystem::exists(path)) {
        bad(path, "no such file");
    }
    const QuietHdf5 quiet;
    const Id file(H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), H5Fclose);
    if (!file.valid()) {
        bad(path, "not an HDF5 file");
    }
    FclibProblem out;
    if (exists(file.get(), "fclib_local")) {
        read_local(path, file.get(), out);
    } else if (exists(file.get(), "fclib_global")) {
        read_global(path, file.get(), out);
    } else {
        bad(path, "neither /fclib_local nor /fclib_global: not an FCLib problem");
    }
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
