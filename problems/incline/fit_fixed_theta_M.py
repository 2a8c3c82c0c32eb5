#!/usr/bin/python3
"""The arrest law with θ_M held at a given value (docs/experiments/incline.md): fits B and θ_m
of θ_stop(H) = (B θ_M + θ_m H)/(H + B) to the thresholds of a study's arrest fit (its
fit-K-points.csv, rows `fitted`), weighted by their errors in θ, the errors of B and θ_m from
the covariance scaled by √(χ²/ν) when χ²/ν > 1 (as `grains study` does, docs/study.md).

    /usr/bin/python3 fit_fixed_theta_M.py DIR/fit-1-points.csv 35
"""
import csv
import sys

import numpy as np
import scipy.optimize as so


def main():
    rows = [r for r in csv.DictReader(open(sys.argv[1])) if r["role"] == "fitted"]
    theta_max = float(sys.argv[2])
    theta = np.array([float(r["x"]) for r in rows])
    sigma = np.array([float(r["sx"]) for r in rows])
    h = np.array([float(r["y"]) for r in rows])

    def residual(p):
        b, theta_min = p
        return ((b * theta_max + theta_min * h) / (h + b) - theta) / sigma

    fit = so.least_squares(residual, [1.0, theta.min() - 1.0])
    dof = len(theta) - 2
    chi2 = float(np.sum(fit.fun ** 2))
    cov = np.linalg.inv(fit.jac.T @ fit.jac) * max(1.0, chi2 / dof)
    err = np.sqrt(np.diag(cov))
    print("theta_M = %g (held): B = %.3f ± %.3f, theta_m = %.3f ± %.3f, chi2/dof = %.2f (%d points)"
          % (theta_max, fit.x[0], err[0], fit.x[1], err[1], chi2 / dof, len(theta)))


if __name__ == "__main__":
    main()
