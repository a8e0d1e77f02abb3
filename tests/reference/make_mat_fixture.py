#!/usr/bin/env python3
"""A small MATLAB v5 log as a lab's MATLAB or SciPy tools write one: tests/reference/log_scipy.mat
(scipy.io.savemat, Debian's python3-scipy). The C++ reader (cacc/convert/table.hpp, matio) must
read it as written; the values follow a formula the test computes again.

    t        N x 1 double, seconds, 500 Hz from 0.1 s
    tau      N x 7 double, tau[i, j] = sin(0.01 * i * (j + 1)) + j
    label    N x 1 uint8, 2 on rows 300-309, 1 on rows 100-199, 0 elsewhere
    data     a struct whose field tau_ext is 7 x N single (turned around: channels x samples),
             data.tau_ext[j, i] = -tau[i, j]
    note     a string (not numeric: skipped)

Usage: /usr/bin/python3 tests/reference/make_mat_fixture.py
"""
import os

import numpy as np
import scipy.io

HERE = os.path.dirname(os.path.abspath(__file__))


def main():
    n = 600
    i = np.arange(n)[:, None]
    tau = np.sin(0.01 * i * (np.arange(7)[None, :] + 1)) + np.arange(7)[None, :]
    label = np.zeros((n, 1), np.uint8)
    label[100:200] = 1
    label[300:310] = 2
    scipy.io.savemat(os.path.join(HERE, "log_scipy.mat"), {
        "t": 0.1 + np.arange(n)[:, None] / 500.0,
        "tau": tau,
        "label": label,
        "data": {"tau_ext": (-tau.T).astype(np.float32)},
        "note": "made by make_mat_fixture.py",
    }, format="5", do_compression=True)
    print("wrote log_scipy.mat")


if __name__ == "__main__":
    main()
