#!/usr/bin/env python3
"""Training throughput (images/s) of the thesis net, batch 32, 2 threads: cacc against Debian's
PyTorch, in one run. A step is forward, categorical cross-entropy, backward and Adam.

Usage: /usr/bin/python3 bench/compare_pytorch_train.py [--bench build/bin/cacc-bench] [--threads 2]
"""
import argparse
import json
import subprocess
import time

import torch

from compare_pytorch import thesis_family


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--bench", default="build/bin/cacc-bench")
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--steps", type=int, default=30)
    args = ap.parse_args()

    torch.set_num_threads(args.threads)
    torch.manual_seed(0)
    net = thesis_family(32, 64, 128, 128).train()
    opt = torch.optim.Adam(net.parameters(), lr=1e-3, eps=1e-7)
    x = torch.rand(32, 3, 32, 32)
    y = torch.randint(0, 3, (32,))
    nll = torch.nn.NLLLoss()

    def step():
        opt.zero_grad()
        loss = nll(torch.log(net(x).clamp(1e-7, 1 - 1e-7)), y)
        loss.backward()
        opt.step()

    for _ in range(3):
        step()
    t0 = time.perf_counter()
    for _ in range(args.steps):
        step()
    torch_ips = 32 * args.steps / (time.perf_counter() - t0)

    name = f"BM_ThesisNet_Train_Batch32_{args.threads}Thread" + ("s" if args.threads > 1 else "")
    out = subprocess.run([args.bench, f"--benchmark_filter={name}", "--benchmark_format=json"],
                         check=True, capture_output=True, text=True).stdout
    ours = json.loads(out)["benchmarks"][0]["images/s"]
    print(f"thesis net, batch 32, {args.threads} threads, Adam")
    print(f"pytorch {torch.__version__}: {torch_ips:8.1f} images/s")
    print(f"cacc ({name}): {ours:8.1f} images/s")
    print(f"ratio cacc / pytorch: {ours / torch_ips:.2f}x")


if __name__ == "__main__":
    main()
