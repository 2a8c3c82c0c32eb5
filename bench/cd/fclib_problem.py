"""Frictional contact problems in the FCLib format (HDF5), read with h5py and scipy.

The local form U = W r + q (W the Delassus operator, D × D blocks per contact, normal component
first) is read from /fclib_local when the file has it; otherwise it is assembled from the global
form of /fclib_global (M v = H r + f, U = Hᵀ v + w):

    W = Hᵀ M⁻¹ H,   q = Hᵀ M⁻¹ f + w,

as grains' own reader does (solvers/cd/fclib_io.cpp), so that both codes solve the same numbers.

Matrix storage (FCLib 3): triplets (nz ≥ 0), compressed columns (nz = −1) or compressed rows
(nz = −2). FCLib's header says that a triplet matrix keeps its row indices in p and its column
indices in i; the files written by Siconos store them the other way round. As in grains, the
orientation of a triplet matrix is decided by its index ranges (which only a non-square matrix
such as H can tell apart; for a square one both readings agree with the documented one).

Also: the natural-map residual of Siconos (since 2020) and of grains' solvers, per contact
ε_c = r_c − P_K(r_c − (u_c + μ_c ‖u_T,c‖ e_N)), 2-norm over contacts, divided by
max(‖q‖, ‖r‖, ‖u‖).
"""

import h5py
import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla


def _matrix(group):
    m = int(group["m"][0])
    n = int(group["n"][0])
    nz = int(group["nz"][0])
    p = group["p"][()]
    i = group["i"][()]
    x = group["x"][()]
    if nz >= 0:
        p, i, x = p[:nz], i[:nz], x[:nz]
        documented = nz == 0 or (p.max() < m and i.max() < n)
        swapped = nz > 0 and i.max() < m and p.max() < n
        if not documented and not swapped:
            raise ValueError(f"triplet matrix with indices outside its {m} × {n} shape")
        rows, columns = (p, i) if documented else (i, p)
        return sp.coo_matrix((x, (rows, columns)), shape=(m, n)).tocsr()
    if nz == -1:
        return sp.csc_matrix((x, i, p[: n + 1]), shape=(m, n)).tocsr()
    if nz == -2:
        return sp.csr_matrix((x, i, p[: m + 1]), shape=(m, n))
    raise ValueError(f"unknown FCLib matrix storage nz = {nz}")


class Problem:
    """dimension, contacts, W (scipy CSR, D·contacts square), q, mu, form ('local'|'global')."""

    def __init__(self, dimension, W, q, mu, form):
        self.dimension = dimension
        self.W = sp.csr_matrix(W)
        self.q = np.ascontiguousarray(q, dtype=float)
        self.mu = np.ascontiguousarray(mu, dtype=float)
        self.contacts = len(self.mu)
        self.form = form
        if self.W.shape != (dimension * self.contacts,) * 2 or len(self.q) != self.W.shape[0]:
            raise ValueError("inconsistent problem sizes")


def read(path):
    with h5py.File(path, "r") as h:
        if "fclib_local" in h:
            g = h["fclib_local"]
            return Problem(
                int(g["spacedim"][0]), _matrix(g["W"]), g["vectors/q"][()], g["vectors/mu"][()],
                "local",
            )
        g = h["fclib_global"]
        if "G" in g and int(g["G/n"][0]) > 0:
            raise ValueError("global problems with equality constraints (G) are not supported")
        M = _matrix(g["M"]).tocsc()
        H = _matrix(g["H"])
        f = g["vectors/f"][()]
        w = g["vectors/w"][()]
        if M.nnz == M.shape[0] and (M.tocoo().row == M.tocoo().col).all():
            inverse = sp.diags(1.0 / M.diagonal())
            MinvH = inverse @ H
            Minvf = inverse @ f
        else:
            lu = spla.splu(M)
            MinvH = sp.csr_matrix(lu.solve(H.toarray()))
            Minvf = lu.solve(f)
        W = (H.T @ MinvH).tocsr()
        W.eliminate_zeros()
        q = H.T @ Minvf + w
        return Problem(int(g["spacedim"][0]), W, q, g["vectors/mu"][()], "global")


def project_on_cone(x, mu):
    """Row-wise projection of x (contacts × D) on the cones K_μ."""
    n = x[:, 0]
    t = np.linalg.norm(x[:, 1:], axis=1)
    p = x.copy()
    polar = mu * t <= -n
    outside = ~(t <= mu * n) & ~polar
    a = (n + mu * t) / (1.0 + mu * mu)
    with np.errstate(invalid="ignore", divide="ignore"):
        s = np.where(outside, mu * a / np.where(t > 0, t, 1.0), 1.0)
    p[outside, 0] = a[outside]
    p[outside, 1:] = x[outside, 1:] * s[outside, None]
    p[polar] = 0.0
    return p


def natural_map_residual(problem, r):
    """Normalised natural-map residual of r (flat, D per contact)."""
    d = problem.dimension
    u = problem.W @ r + problem.q
    R = r.reshape(-1, d)
    U = u.reshape(-1, d)
    Uhat = U.copy()
    Uhat[:, 0] += problem.mu * np.linalg.norm(U[:, 1:], axis=1)
    e = R - project_on_cone(R - Uhat, problem.mu)
    scale = max(np.linalg.norm(problem.q), np.linalg.norm(r), np.linalg.norm(u))
    return float(np.linalg.norm(e) / scale) if scale > 0 else 0.0
