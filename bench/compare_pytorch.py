#!/usr/bin/env python3
"""ThesisNet batch-1 single-thread latency: cacc (cacc-bench) against Debian's PyTorch, in one go.

PyTorch runs in its best single-thread mode (torch.jit.trace + freeze + optimize_for_inference,
which uses oneDNN) and, for context, in eager mode. Prints both figures and the ratio.

Usage: /usr/bin/python3 bench/compare_pytorch.py [--bench build/bin/cacc-bench] [--net thesis|tuned]
"""
import argparse
import json
import statistics
import subprocess
import time

import torch
import torch.nn as nn


def thesis_family(f1, f2, f3, units, classes=3):
    """The thesis net in PyTorch's native NCHW layout (weights do not matter for timing)."""
    layers, cin = [], 3
    for f, k, drop in ((f1, 5, None), (f1, 3, 0.2), (f2, 3, None), (f2, 3, 0.3),
                       (f3, 3, None), (f3, 3, 0.4)):
        layers += [nn.Conv2d(cin, f, k, padding=k // 2), nn.ReLU(), nn.BatchNorm2d(f, eps=1e-3)]
        cin = f
        if drop is not None:
            layers += [nn.MaxPool2d(2), nn.Dropout(drop)]
    layers += [nn.Flatten(), nn.Linear(4 * 4 * f3, units), nn.ReLU(),
               nn.BatchNorm1d(units, eps=1e-3), nn.Dropout(0.5), nn.Linear(units, classes),
               nn.Softmax(dim=1)]
    return nn.Sequential(*layers).eval()


NETS = {"thesis": ((32, 64, 128, 128), "BM_ThesisNet_Batch1"),
        "tuned": ((64, 64, 64, 64), "BM_TunedNet_Batch1")}


def time_ms(fn, x, iters):
    with torch.no_grad():
        for _ in range(max(10, iters // 10)):
            fn(x)
        samples = []
        for _ in range(iters):
            t0 = time.perf_counter()
            fn(x)
            samples.append((time.perf_counter() - t0) * 1e3)
    return statistics.median(samples)


def cacc_ms(bench, name):
    out = subprocess.run([bench, f"--benchmark_filter=^{name}$", "--benchmark_format=json",
                          "--benchmark_repetitions=5", "--benchmark_report_aggregates_only=true"],
                         check=True, capture_output=True, text=True).stdout
    runs = json.loads(out)["benchmarks"]
    med = next(b for b in runs if b.get("aggregate_name") == "median")
    scale = {"ns": 1e-6, "us": 1e-3, "ms": 1.0, "s": 1e3}[med["time_unit"]]
    return med["real_time"] * scale, med.get("GFLOP", 0.0)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--bench", default="build/bin/cacc-bench")
    ap.add_argument("--net", choices=NETS, default="thesis")
    ap.add_argument("--iters", type=int, default=300)
    args = ap.parse_args()

    torch.set_num_threads(1)
    torch.manual_seed(0)
    sizes, bench_name = NETS[args.net]
    model = thesis_family(*sizes)
    x = torch.rand(1, 3, 32, 32)
    with torch.no_grad():
        fast = torch.jit.optimize_for_inference(torch.jit.freeze(torch.jit.trace(model, x)))
    eager = time_ms(model, x, max(50, args.iters // 5))
    best = time_ms(fast, x, args.iters)
    ours, gflops = cacc_ms(args.bench, bench_name)

    print(f"network: {args.net} net, batch 1, single thread")
    print(f"pytorch {torch.__version__} eager:                                   {eager:.3f} ms")
    print(f"pytorch {torch.__version__} jit.trace+freeze+optimize_for_inference: {best:.3f} ms")
    print(f"cacc ({bench_name}):                               {ours:.3f} ms ({gflops:.1f} GFLOP/s)")
    print(f"ratio pytorch_best / cacc: {best / ours:.2f}x")


if __name__ == "__main__":
    main()
