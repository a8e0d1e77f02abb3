#!/usr/bin/env python3
"""A small torque log written by h5py, as a lab's Python tools would write one
(docs/log-format.md): tests/reference/log_h5py.h5. The C++ reader must read it as written.

Usage: /usr/bin/python3 tests/reference/make_log_fixture.py
"""
import os

import h5py
import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))


def main():
    rng = np.random.default_rng(1)
    n, j = 500, 7
    tau = rng.standard_normal((n, j))
    tau[:, 2] += 5.0
    label = np.zeros(n, dtype=np.uint8)
    label[100:200] = 1
    label[300:320] = 2
    ev = np.dtype([("start_ms", "<i8"), ("end_ms", "<i8"), ("class", "u1"), ("link", "<i4"),
                   ("peak_force_n", "<f8"), ("description", h5py.string_dtype())])
    events = np.array([(1100, 1200, 1, 6, 22.5, "wipe 1"), (1300, 1320, 2, 3, 180.0, "impact")],
                      dtype=ev)
    with h5py.File(os.path.join(HERE, "log_h5py.h5"), "w") as f:
        d = f.create_dataset("tau_ext", data=tau)
        d.attrs["sample_rate_hz"] = 1000.0
        d.attrs["joint_names"] = [f"left_arm_{k}" for k in range(j)]
        d.attrs["joint_ids"] = np.arange(11, 18, dtype=np.int64)
        f["time_ms"] = np.arange(1000, 1000 + n, dtype=np.int64)
        f["label"] = label
        f["events"] = events
        # A lab's own layout: another path, float32, no attributes, ten columns.
        f.create_dataset("alfred.telemetry/tau_ext", data=rng.standard_normal((n, 10)).astype("f4"))
    # The thesis's images of joint 14 around the labelled contact, exactly as
    # read_data.create_predict_images cut and drew them: samples [i - 50, i + 50) of the column.
    import warnings

    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plot
    warnings.filterwarnings("ignore", message="Only one segment")
    out = os.path.join(HERE, "spec_from_log")
    os.makedirs(out, exist_ok=True)
    col = tau[:, 3]  # joint id 14
    for ms in (1100, 1101, 1102, 1310):
        i = ms - 1000  # sample index: time_ms starts at 1000
        plot.close()
        plot.specgram(col[i - 50:i + 50], Fs=1000)
        plot.tight_layout()
        plot.axis("off")
        # Not named like the thesis's files: these are renders of this synthetic log.
        plot.savefig(os.path.join(out, f"joint14_ms{ms}.png"), bbox_inches="tight",
                     transparent=True, pad_inches=0)
    print("wrote log_h5py.h5 and spec_from_log/")


if __name__ == "__main__":
    main()
