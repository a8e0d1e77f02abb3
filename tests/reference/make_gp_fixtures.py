#!/usr/bin/env python3
"""scikit-learn's Gaussian process (Matern nu=2.5 with ARD length scales, a constant signal
variance, a white noise term) on fixed points, as the C++ GP must reproduce it:
tests/reference/gp.json.
  - fixed: the hyper-parameters given (optimizer=None): posterior mean and std at test points and
    the log marginal likelihood;
  - fitted: sklearn's own fit (L-BFGS-B, 20 restarts) and its log marginal likelihood, the optimum
    the C++ fit must reach on standardised targets.

Usage: /usr/bin/python3 tests/reference/make_gp_fixtures.py
"""
import json
import os

import numpy as np
from sklearn.gaussian_process import GaussianProcessRegressor
from sklearn.gaussian_process.kernels import ConstantKernel, Matern, WhiteKernel

HERE = os.path.dirname(os.path.abspath(__file__))


def main():
    rng = np.random.default_rng(5)
    X = rng.random((14, 3))
    y = np.sin(4 * X[:, 0]) + 0.5 * X[:, 1] ** 2 - 0.3 * X[:, 2] + 0.05 * rng.standard_normal(14)
    Xt = rng.random((6, 3))
    length, signal, noise = [0.4, 0.9, 2.0], 1.7, 0.03
    kernel = ConstantKernel(signal, "fixed") * Matern(length, "fixed", nu=2.5) + \
        WhiteKernel(noise, "fixed")
    gp = GaussianProcessRegressor(kernel, alpha=0.0, optimizer=None, normalize_y=False).fit(X, y)
    # sklearn's predict std includes the WhiteKernel's noise: take the latent function's
    k_star = ConstantKernel(signal) * Matern(length, nu=2.5)
    mean = gp.predict(Xt)
    Kxx = k_star(X) + noise * np.eye(len(X))
    Ks = k_star(Xt, X)
    var = signal - np.einsum("ij,ji->i", Ks, np.linalg.solve(Kxx, Ks.T))
    fixed = {"length": length, "signal": signal, "noise": noise,
             "mean": mean.tolist(), "std": np.sqrt(np.maximum(var, 0)).tolist(),
             "log_marginal_likelihood": float(gp.log_marginal_likelihood_value_)}

    z = (y - y.mean()) / y.std(ddof=1)
    bounds = dict(length_scale_bounds=(1e-2, 1e2))
    kernel = ConstantKernel(1.0, (1e-2, 1e2)) * Matern([0.5] * 3, nu=2.5, **bounds) + \
        WhiteKernel(1e-2, (1e-6, 1.0))
    fit = GaussianProcessRegressor(kernel, n_restarts_optimizer=20, random_state=0).fit(X, z)
    fitted = {"log_marginal_likelihood": float(fit.log_marginal_likelihood_value_),
              "kernel": str(fit.kernel_)}

    with open(os.path.join(HERE, "gp.json"), "w") as f:
        json.dump({"X": X.tolist(), "y": y.tolist(), "X_test": Xt.tolist(), "fixed": fixed,
                   "fitted": fitted}, f, indent=1)
        f.write("\n")


if __name__ == "__main__":
    main()
