#!/usr/bin/python3
"""Plots of a grains study (docs/study.md): for each fit of the study, its points per method
with their error bars, the fitted law per method, and the published law (dashed) when the
study gives its reference parameters.

    /usr/bin/python3 plot_study.py DIR      # reads DIR/table.csv, DIR/fits.csv and
                                            # DIR/fit-K-points.csv

Writes DIR/fit-K.png, K = 1, 2, … in the order of the study's [[fit]] tables. An arrest fit
(arrest thresholds) draws its runs, arrested hollow and flowing filled, and the thresholds
fitted with their brackets.
"""
import csv
import math
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def law_value(law, p, x):
    if law == "linear":
        return p[0] + p[1] * x
    if law == "proportional":
        return p[0] * x
    if law == "arrest":
        return p[0] * (p[1] - x) / (x - p[2])
    raise ValueError(law)


def number(text):
    try:
        return float(text)
    except ValueError:
        return math.nan


def split_axis(name):
    """An axis "QUANTITY / values.NAME": the quantity and the divisor's column (or None)."""
    if "/" not in name:
        return name.strip(), None
    quantity, divisor = name.split("/", 1)
    return quantity.strip(), divisor.strip()


def column(row, name):
    """The mean and standard error of a series, or a point's value (error 0), over the
    point's divisor value if the axis has one."""
    quantity, divisor = split_axis(name)
    scale = number(row.get(divisor, "nan")) if divisor else 1.0
    if quantity.startswith("values."):
        return number(row.get(quantity, "nan")) / scale, 0.0
    return (number(row.get(quantity, "nan")) / scale,
            number(row.get(quantity + "_se", "nan")) / abs(scale))


def settled(row, name):
    quantity = split_axis(name)[0]
    return quantity.startswith("values.") or row.get(quantity + "_steady") == "1"


def read_points(directory, k):
    path = os.path.join(directory, "fit-%d-points.csv" % k)
    if not os.path.exists(path):
        return []
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def main():
    directory = sys.argv[1]
    with open(os.path.join(directory, "table.csv"), newline="") as f:
        rows = list(csv.DictReader(f))
    with open(os.path.join(directory, "fits.csv"), newline="") as f:
        fits = list(csv.DictReader(f))
    order = []
    for fit in fits:
        if fit["fit"] not in order:
            order.append(fit["fit"])
    markers = ["o", "s", "^", "D", "v"]
    for k, name in enumerate(order, start=1):
        entries = [f for f in fits if f["fit"] == name]
        first = entries[0]
        law, xname, yname = first["law"], first["x"], first["y"]
        fig, ax = plt.subplots(figsize=(5.5, 4.0))
        methods = []
        for f in entries:
            if f["method"] not in methods:
                methods.append(f["method"])
        xs_all = []
        points = read_points(directory, k)
        arrest = any(q["role"] in ("arrested", "flowing") for q in points)
        for m, method in enumerate(methods):
            # Points whose axes have not settled are drawn hollow: the fit leaves them out.
            used = ([], [], [], [])
            unsettled = ([], [], [], [])
            for r in ([] if arrest else rows):
                if r["method"] != method:
                    continue
                x, sx = column(r, xname)
                y, sy = column(r, yname)
                if not (math.isfinite(x) and math.isfinite(y)):
                    continue
                target = used if settled(r, xname) and settled(r, yname) else unsettled
                for lst, v in zip(target, (x, y, sx, sy)):
                    lst.append(v if math.isfinite(v) else 0.0)
            marker = markers[m % len(markers)]
            if arrest:
                # Runs arrested hollow, flowing filled (the seed's Fig. 18a); the thresholds
                # bracketed between them are the points fitted.
                for role, face in (("arrested", "none"), ("flowing", "C%d" % m)):
                    sel = [q for q in points if q["method"] == method and q["role"] == role]
                    ax.plot([number(q["x"]) for q in sel], [number(q["y"]) for q in sel], "o",
                            ms=4, mfc=face, color="C%d" % m, label="%s, %s" % (method, role))
                for q in points:
                    if q["method"] == method and q["role"] == "fitted":
                        for lst, v in zip(used, ("x", "y", "sx", "sy")):
                            lst.append(number(q[v]))
                ax.errorbar(used[0], used[1], xerr=used[2], fmt="s", ms=5, capsize=3,
                            color="k", label=method + ", threshold")
                used = ([], [], [], [])
                xs_all += [number(q["x"]) for q in points if q["method"] == method]
            xs = used[0] + unsettled[0] + (xs_all if arrest else [])
            xs_all += [] if arrest else xs
            if not arrest:
                ax.errorbar(used[0], used[1], xerr=used[2], yerr=used[3], fmt=marker, ms=4,
                            capsize=2, label=method, color="C%d" % m)
            if unsettled[0]:
                ax.errorbar(unsettled[0], unsettled[1], xerr=unsettled[2], yerr=unsettled[3],
                            fmt=marker, ms=4, capsize=2, mfc="none", color="C%d" % m,
                            label=method + ", not settled")
            params = [f for f in entries if f["method"] == method]
            if xs and params and all(p["ok"] == "1" for p in params):
                p = [number(q["value"]) for q in params]
                lo, hi = min(xs), max(xs)
                if law == "arrest":
                    lo = max(lo, p[2] + 0.02 * (hi - p[2]))  # the law diverges at x = p2
                grid = [lo + (hi - lo) * i / 100.0 for i in range(101)]
                ax.plot(grid, [law_value(law, p, x) for x in grid], color="C%d" % m,
                        label=method + " fit: " + ", ".join(
                            "%s = %.3g ± %.2g" % (q["parameter"], number(q["value"]),
                                                  number(q["error"])) for q in params))
        refs = [number(f["reference"]) for f in entries if f["method"] == methods[0]]
        if xs_all and refs and all(math.isfinite(r) for r in refs):
            lo, hi = min(xs_all), max(xs_all)
            if law == "arrest":
                lo = max(lo, refs[2] + 0.02 * (hi - refs[2]))
            grid = [lo + (hi - lo) * i / 100.0 for i in range(101)]
            ax.plot(grid, [law_value(law, refs, x) for x in grid], "k--", lw=1,
                    label="reference: " + ", ".join("%.3g" % r for r in refs))
        if law == "arrest":
            ys = [number(q["y"]) for q in points] or [1.0]
            ax.set_ylim(0.0, 1.5 * max(ys))
        ax.set_xlabel(xname)
        ax.set_ylabel(yname)
        ax.set_title(name)
        ax.legend(fontsize=7)
        fig.tight_layout()
        fig.savefig(os.path.join(directory, "fit-%d.png" % k), dpi=120)
        plt.close(fig)


if __name__ == "__main__":
    main()
