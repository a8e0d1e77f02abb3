#!/usr/bin/env python3
"""Windows per second of the thesis's image path against cacc's direct tensor path.

The thesis drew every window with matplotlib and saved it (read_data.plot_raw_spec), then read it
back with skimage, resized it and applied CLAHE. This times the drawing and saving alone (the
cheaper half) and runs BM_SpectrogramTensor from cacc-bench for the whole of cacc's path.

Usage: /usr/bin/python3 bench/compare_matplotlib.py [--bench build/bin/cacc-bench] [--windows 50]
"""
import argparse
import json
import os
import subprocess
import tempfile
import time
import warnings

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plot  # noqa: E402
import numpy as np  # noqa: E402

warnings.filterwarnings("ignore", message="Only one segment")


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--bench", default="build/bin/cacc-bench")
    ap.add_argument("--windows", type=int, default=50)
    args = ap.parse_args()
    x = np.random.default_rng(0).standard_normal(args.windows + 100)
    with tempfile.TemporaryDirectory() as d:
        t0 = time.perf_counter()
        for i in range(args.windows):
            plot.close()
            plot.specgram(x[i:i + 100], Fs=1000)
            plot.tight_layout()
            plot.axis("off")
            plot.savefig(os.path.join(d, f"w{i}.png"), bbox_inches="tight", transparent=True,
                         pad_inches=0)
        mpl = args.windows / (time.perf_counter() - t0)
    out = subprocess.run([args.bench, "--benchmark_filter=^BM_SpectrogramTensor$",
                          "--benchmark_format=json"], check=True, capture_output=True,
                         text=True).stdout
    ours = json.loads(out)["benchmarks"][0]["windows/s"]
    print(f"matplotlib {matplotlib.__version__} specgram + savefig (thesis): {mpl:10.1f} windows/s")
    print(f"cacc BM_SpectrogramTensor (window -> 32x32x3 tensor):  {ours:10.1f} windows/s")
    print(f"ratio: {ours / mpl:.0f}x")


if __name__ == "__main__":
    main()
