#!/usr/bin/python3
"""Force-chain picture of one frame of a grains run file (HDF5, docs/output.md).

`grains picture` calls this script (the program carries a copy of it); it serves users' own
post-processing as well:

    /usr/bin/python3 force_chains.py RUN.h5 --out FILE.png|FILE.svg [--frame K]
        [--colour speed|spin|coordination|none] [--slab AXIS:LOW:HIGH]

draws, as in Radjai's force-chain pictures (the seed's Figure 2):
  - each contact of frame K that carries a normal force as a segment between the centres of
    its two grains (the branch vector l = x_j + s (.) L - x_i, s the raw periodic shift,
    across periodic images; a contact with a wall from the grain's centre to the contact point),
    its width proportional to the normal force |f . n|, the mean over the drawn contacts being
    0.15 mean diameters wide;
  - the grains as circles of their diameter, coloured by a quantity: speed |v|, spin (2D the
    signed omega, 3D |omega|), coordination (force-bearing contacts of each grain), or none;
  - in 3D, the grains whose centres lie in a slab LOW <= x_AXIS < HIGH (default: a central slab
    two mean diameters thick normal to the last axis), and the contacts between two of them,
    projected on the two other axes.
K counts from 0; negative K counts from the end (-1, the default, is the last frame).
The format follows the suffix of FILE (.png or .svg). Debian's python3-h5py and
python3-matplotlib are all it needs.

SVG structure (what tests count): the force segments of the contacts are the paths of the group
id="force_chains", one per contact; the second segment of a contact across a periodic face
(drawn from the other grain, so that both sides of the picture show it) is in the group
id="force_chains_images".
"""
import argparse
import os
import sys

import h5py
import numpy as np

AXES = "xyz"
MEAN_WIDTH = 0.15  # width of a segment carrying the mean normal force, in mean diameters


def parse_slab(text, dimension):
    """'z:0.5:2.5' or '2:0.5:2.5' -> (axis, low, high)."""
    parts = text.split(":")
    if len(parts) != 3:
        raise ValueError(f"--slab {text}: expected AXIS:LOW:HIGH, e.g. z:1.0:3.0")
    name, low, high = parts
    axis = AXES.index(name) if name in AXES else int(name)
    if not 0 <= axis < dimension:
        raise ValueError(f"--slab {text}: axis {name} is not an axis of a {dimension}D run")
    low, high = float(low), float(high)
    if not low < high:
        raise ValueError(f"--slab {text}: LOW must be below HIGH")
    return axis, low, high


def read_frame(path, frame):
    """Everything the picture needs from frame `frame` (negative: from the end)."""
    with h5py.File(path, "r") as f:
        names = sorted(f["frames"].keys()) if "frames" in f else []
        if not -len(names) <= frame < len(names):
            raise ValueError(f"{path}: frame {frame} requested, the file holds {len(names)} frames")
        g = f["frames"][names[frame]]
        r = {
            "dimension": int(f.attrs["dimension"]),
            "method": f.attrs.get("method", ""),
            "time": float(g.attrs["time"]),
            "index": names.index(names[frame]),
            "diameter": f["grains/diameter"][()],
            "fixed": f["grains/fixed"][()].astype(bool),
            "position": g["position"][()],
            "velocity": g["velocity"][()],
            "spin": g["angular_velocity"][()],
            "i": g["contacts/i"][()].astype(np.int64),
            "j": g["contacts/j"][()].astype(np.int64),
            "shift": g["contacts/shift"][()],
            "normal": g["contacts/normal"][()],
            "force": g["contacts/force"][()],
            "gap": g["contacts/gap"][()] if "gap" in g["contacts"] else None,
        }
        d = r["dimension"]
        r["wall_point"] = g["wall_point"][()] if "wall_point" in g else np.zeros((0, d))
        r["wall_normal"] = f["walls/normal"][()] if "walls" in f else np.zeros((0, d))
        if "box" in f:
            r["lower"] = np.asarray(f["box"].attrs["lower"], dtype=float)
            r["upper"] = np.asarray(f["box"].attrs["upper"], dtype=float)
            r["periodic"] = np.asarray(f["box"].attrs["periodic"]).astype(bool)
        else:
            r["lower"] = r["upper"] = None
            r["periodic"] = np.zeros(d, dtype=bool)
    if isinstance(r["method"], bytes):
        r["method"] = r["method"].decode()
    return r


def branches(r):
    """Segments of the contacts: (start, end, |f.n|, i, j, crosses a periodic face)."""
    n = len(r["diameter"])
    x, radius = r["position"], 0.5 * r["diameter"]
    i, j = r["i"], r["j"]
    fn = np.abs(np.einsum("ij,ij->i", r["force"], r["normal"])) if len(i) else np.zeros(0)
    length = (r["upper"] - r["lower"]) if r["lower"] is not None else np.zeros(r["dimension"])
    start = x[i] if len(i) else np.zeros((0, r["dimension"]))
    end = np.array(start, copy=True)
    crosses = np.zeros(len(i), dtype=bool)
    gap = r["gap"] if r["gap"] is not None else np.zeros(len(i))
    for k in range(len(i)):
        if j[k] < n:
            l = x[j[k]] + r["shift"][k] * length - x[i[k]]
            # In a deforming or Lees-Edwards cell the box of the file is the cell at t = 0: a
            # branch that does not join two touching spheres is rebuilt from the normal
            # (centres at r_i + r_j + gap along it).
            touching = radius[i[k]] + radius[j[k]] + gap[k]
            if abs(np.linalg.norm(l) - touching) > 0.05 * touching:
                l = r["normal"][k] * touching
            end[k] = x[i[k]] + l
            crosses[k] = np.any(r["shift"][k] != 0)
        else:
            w = j[k] - n
            p, nw = r["wall_point"][w], r["wall_normal"][w]
            end[k] = x[i[k]] - nw * np.dot(x[i[k]] - p, nw)  # contact point on the wall's plane
    return start, end, fn, crosses


def main(argv):
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("run", help="run file (HDF5)")
    parser.add_argument("--out", required=True, help="FILE.png or FILE.svg")
    parser.add_argument("--frame", type=int, default=-1, help="frame (negative: from the end)")
    parser.add_argument("--colour", default="speed", choices=["speed", "spin", "coordination", "none"])
    parser.add_argument("--slab", default="", help="3D: AXIS:LOW:HIGH (default: central, 2 d)")
    args = parser.parse_args(argv)
    suffix = os.path.splitext(args.out)[1].lower()
    if suffix not in (".png", ".svg"):
        raise ValueError(f"--out {args.out}: the suffix must be .png or .svg")

    r = read_frame(args.run, args.frame)
    d = r["dimension"]
    n = len(r["diameter"])
    x = r["position"]
    d_mean = float(np.mean(r["diameter"])) if n else 1.0
    start, end, fn, crosses = branches(r)
    bearing = fn > 0.0

    # The plane of the picture: 2D as is; 3D a slab projected on the two other axes.
    shown = np.ones(n, dtype=bool)
    plane = [0, 1]
    title_slab = ""
    if d == 3:
        if args.slab:
            axis, low, high = parse_slab(args.slab, d)
        else:
            axis = 2
            if r["lower"] is not None:
                centre = 0.5 * (r["lower"][axis] + r["upper"][axis])
            else:
                centre = 0.5 * (x[:, axis].min() + x[:, axis].max()) if n else 0.0
            low, high = centre - d_mean, centre + d_mean
        plane = [a for a in range(3) if a != axis]
        shown = (x[:, axis] >= low) & (x[:, axis] < high)
        title_slab = f", slab {low:.4g} <= {AXES[axis]} < {high:.4g}"
        if len(fn):  # both centres in the slab; for a wall, the grain's
            far = (end[:, axis] >= low) & (end[:, axis] < high)
            bearing &= shown[r["i"]] & (far | (r["j"] >= n))
    elif args.slab:
        raise ValueError("--slab is for 3D runs; this run is 2D")

    coordination = np.zeros(n)
    for k in np.nonzero(fn > 0.0)[0]:
        coordination[r["i"][k]] += 1
        if r["j"][k] < n:
            coordination[r["j"][k]] += 1
    spin = r["spin"]
    if args.colour == "speed":
        value, label, cmap = np.linalg.norm(r["velocity"], axis=1), "speed |v|", "viridis"
    elif args.colour == "spin":
        if d == 2:
            value, label, cmap = spin[:, 0], "spin ω", "coolwarm"
        else:
            value, label, cmap = np.linalg.norm(spin, axis=1), "spin |ω|", "viridis"
    elif args.colour == "coordination":
        value, label, cmap = coordination, "force-bearing contacts", "viridis"
    else:
        value, label, cmap = None, "", None

    import matplotlib

    matplotlib.use("Agg")
    matplotlib.rcParams["svg.fonttype"] = "none"
    import matplotlib.pyplot as plt
    from matplotlib.collections import EllipseCollection, LineCollection

    px = x[:, plane] if n else np.zeros((0, 2))
    ends = np.concatenate([px, start[:, plane], end[:, plane]]) if n else np.zeros((1, 2))
    radius = 0.5 * r["diameter"]
    if r["lower"] is not None:
        lo, hi = r["lower"][plane].copy(), r["upper"][plane].copy()
        for k, a in enumerate(plane):
            if not r["periodic"][a]:  # a box bounds only the neighbour grid off the periodic axes
                lo[k] = (px[shown, k] - radius[shown]).min() if shown.any() else lo[k]
                hi[k] = (px[shown, k] + radius[shown]).max() if shown.any() else hi[k]
    else:
        lo = (ends.min(axis=0) - 0.25 * d_mean) if n else np.zeros(2)
        hi = (ends.max(axis=0) + 0.25 * d_mean) if n else np.ones(2)
    margin = 0.02 * max(hi - lo)
    lo, hi = lo - margin, hi + margin
    span = np.maximum(hi - lo, 1e-300)

    width_in = 7.0
    plot_w, plot_h = width_in, width_in * span[1] / span[0]
    if plot_h > 9.0:  # tall scenes: fit the height
        plot_w, plot_h = plot_w * 9.0 / plot_h, 9.0
    bar = 1.1 if value is not None else 0.0
    top = 0.45
    fig = plt.figure(figsize=(plot_w + bar + 0.1, plot_h + top + 0.1))
    W, H = fig.get_size_inches()
    ax = fig.add_axes([0.05 / W, 0.05 / H, plot_w / W, plot_h / H])
    ax.set_xlim(lo[0], hi[0])
    ax.set_ylim(lo[1], hi[1])
    ax.set_aspect("equal")
    ax.set_axis_off()
    points_per_unit = 72.0 * plot_w / span[0]

    idx = np.nonzero(shown)[0]
    if len(idx):
        faces = None
        grains = EllipseCollection(
            2 * radius[idx], 2 * radius[idx], np.zeros(len(idx)), units="xy", offsets=px[idx],
            offset_transform=ax.transData, edgecolors="0.35", linewidths=0.3, zorder=1)
        if value is not None:
            grains.set_array(value[idx])
            grains.set_cmap(cmap)
            if args.colour == "spin" and d == 2:
                m = max(float(np.abs(value[idx]).max()), 1e-300)
                grains.set_clim(-m, m)
            faces = grains
        else:
            grains.set_facecolor("0.9")
        grains.set_alpha(0.55)
        grains.set_gid("grains")
        ax.add_collection(grains)
        fixed = idx[r["fixed"][idx]]
        if len(fixed):
            boundary = EllipseCollection(
                2 * radius[fixed], 2 * radius[fixed], np.zeros(len(fixed)), units="xy",
                offsets=px[fixed], offset_transform=ax.transData, facecolors="0.55",
                edgecolors="0.3", linewidths=0.3, zorder=1.5)
            ax.add_collection(boundary)
        if faces is not None:
            cax = fig.add_axes([(plot_w + 0.25) / W, 0.05 / H + 0.1 * plot_h / H, 0.18 / W,
                                0.8 * plot_h / H])
            fig.colorbar(faces, cax=cax, label=label)

    for w in range(len(r["wall_normal"])):  # walls: lines in the plane of the picture
        nw, p = r["wall_normal"][w][plane], r["wall_point"][w][plane]
        if np.linalg.norm(nw) < 1e-12:
            continue
        t = np.array([-nw[1], nw[0]]) / np.linalg.norm(nw)
        reach = 2.0 * float(np.linalg.norm(span))
        c = 0.5 * (lo + hi)
        q = p + t * np.dot(c - p, t)
        ax.plot([q[0] - reach * t[0], q[0] + reach * t[0]],
                [q[1] - reach * t[1], q[1] + reach * t[1]], color="0.2", lw=1.5, zorder=0.5)

    drawn = np.nonzero(bearing)[0]
    mean = float(fn[drawn].mean()) if len(drawn) else 1.0
    widths = fn[drawn] / mean * MEAN_WIDTH * d_mean * points_per_unit
    segments = np.stack([start[drawn][:, plane], end[drawn][:, plane]], axis=1) if len(drawn) \
        else np.zeros((0, 2, 2))
    chains = LineCollection(segments, linewidths=widths, colors="firebrick", capstyle="round",
                            zorder=2)
    chains.set_gid("force_chains")
    ax.add_collection(chains)
    images = drawn[crosses[drawn]]
    if len(images):
        # The same contact seen from grain j: from x_j to x_j - l.
        jx = x[r["j"][images]]
        seg = np.stack([jx[:, plane], (jx - (end[images] - start[images]))[:, plane]], axis=1)
        wide = fn[images] / mean * MEAN_WIDTH * d_mean * points_per_unit
        mirror = LineCollection(seg, linewidths=wide, colors="firebrick", capstyle="round",
                                zorder=2)
        mirror.set_gid("force_chains_images")
        ax.add_collection(mirror)

    fig.text(0.05 / W, (plot_h + 0.12) / H,
             f"{os.path.basename(args.run)}: {r['method']}, frame {r['index']}, t = {r['time']:.6g}"
             f"{title_slab}; {len(drawn)} force-bearing contacts, width ∝ |f·n| "
             f"(mean {mean:.4g})", fontsize=8)
    fig.savefig(args.out, dpi=150)
    plt.close(fig)
    print(f"{args.out}: frame {r['index']} (t = {r['time']:.6g}), {int(shown.sum())} grains, "
          f"{len(drawn)} contacts drawn")
    return 0


if __name__ == "__main__":
    try:
        sys.exit(main(sys.argv[1:]))
    except (ValueError, OSError, KeyError) as e:
        print(f"force_chains.py: {e}", file=sys.stderr)
        sys.exit(1)
