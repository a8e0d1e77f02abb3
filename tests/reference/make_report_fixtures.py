#!/usr/bin/env python3
"""scikit-learn's classification_report and confusion_matrix on fixed predictions, as the C++
metrics must print them: tests/reference/reports.h5 (/case<i>/y_true, /y_pred, attrs report).

Usage: /usr/bin/python3 tests/reference/make_report_fixtures.py
"""
import os
import warnings

import h5py
import numpy as np
from sklearn.metrics import classification_report, confusion_matrix

HERE = os.path.dirname(os.path.abspath(__file__))
warnings.filterwarnings("ignore")  # zero-division warnings: the report prints 0.00, as asked


def main():
    rng = np.random.default_rng(8)
    names = ["No Contact", "Contact", "Collision"]
    cases = []
    y = rng.integers(0, 3, 200)
    p = np.where(rng.random(200) < 0.7, y, rng.integers(0, 3, 200))
    cases.append((y, p, names, 2))
    y = rng.integers(0, 3, 37)
    p = np.zeros(37, dtype=int)  # one class predicted only: zero precision elsewhere
    cases.append((y, p, names, 2))
    y = rng.integers(0, 4, 1234)
    p = np.where(rng.random(1234) < 0.85, y, rng.integers(0, 4, 1234))
    cases.append((y, p, names + ["Contact+Collision"], 4))
    with h5py.File(os.path.join(HERE, "reports.h5"), "w") as f:
        for i, (y, p, n, digits) in enumerate(cases):
            g = f.create_group(f"case{i}")
            g["y_true"] = y.astype(np.int64)
            g["y_pred"] = p.astype(np.int64)
            g.attrs["names"] = n
            g.attrs["digits"] = digits
            g.attrs["report"] = classification_report(y, p, labels=list(range(len(n))),
                                                      target_names=n, digits=digits,
                                                      zero_division=0)
            g["confusion"] = confusion_matrix(y, p, labels=list(range(len(n))))
    print("wrote reports.h5")


if __name__ == "__main__":
    main()
