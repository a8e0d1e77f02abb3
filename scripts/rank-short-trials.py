#!/usr/bin/python3
"""Do short trials rank configurations as long ones do? (docs/tuning.md, "Short trials").

Trains each configuration below for 27 epochs (no early stopping) in each of SETTINGS and
compares the validation accuracy after 1, 3 and 9 epochs with the one after 27 by Spearman's rank
correlation. The training itself is the same in every setting (what changes is what is validated:
the statistics and the average), so one history per setting gives every budget: a Hyperband
trial of E epochs is the first E epochs of such a run.

usage: scripts/rank-short-trials.py DATASET OUT_DIR [--bin build/bin]
"""
import argparse
import csv
import os
import subprocess
import sys

# The ThesisNet (and the tuned shape of its family) and profile families, run-time hyper-parameters (the tuner's spaces also vary
# compiled shapes; those need a candidate compiled per shape).
CONFIGS = [
    ("thesis", ["--inner-optimiser", "adam", "--learning-rate", "1e-3"]),
    ("thesis", ["--inner-optimiser", "adam", "--learning-rate", "1e-4"]),
    ("thesis", ["--inner-optimiser", "adam", "--learning-rate", "1e-2"]),
    ("thesis", ["--inner-optimiser", "rms", "--learning-rate", "1e-3"]),
    ("thesis", ["--inner-optimiser", "sgd", "--learning-rate", "1e-2", "--momentum", "0.9"]),
    ("thesis", ["--inner-optimiser", "adam", "--learning-rate", "1e-3", "--dropout", "0.5"]),
    ("profile", ["--inner-optimiser", "adam", "--learning-rate", "1e-3"]),
    ("profile", ["--inner-optimiser", "adam", "--learning-rate", "1e-4"]),
    ("profile", ["--inner-optimiser", "adam", "--learning-rate", "1e-2"]),
    ("profile", ["--inner-optimiser", "rms", "--learning-rate", "1e-3"]),
    ("profile", ["--inner-optimiser", "sgd", "--learning-rate", "1e-2", "--momentum", "0.9"]),
    ("profile", ["--inner-optimiser", "adam", "--learning-rate", "1e-3", "--dropout", "0.5"]),
    ("profile", ["--inner-optimiser", "rms", "--learning-rate", "1e-4"]),
    ("tuned", ["--inner-optimiser", "adam", "--learning-rate", "1e-3"]),
]
BUDGETS = [1, 3, 9]
# What is validated: Keras' moving BatchNorm statistics, precise BatchNorm (the default), and
# precise BatchNorm with the weight average warmed up (--ema-warmup).
SETTINGS = [("keras", ["--precise-batchnorm", "0"]), ("precise", []),
            ("warmup", ["--ema-warmup"])]
LONG = 27


def ranks(v):
    order = sorted(range(len(v)), key=lambda i: v[i])
    r = [0.0] * len(v)
    i = 0
    while i < len(order):  # ties share their mean rank
        j = i
        while j + 1 < len(order) and v[order[j + 1]] == v[order[i]]:
            j += 1
        for k in range(i, j + 1):
            r[order[k]] = (i + j) / 2 + 1
        i = j + 1
    return r


def spearman(a, b):
    ra, rb = ranks(a), ranks(b)
    ma, mb = sum(ra) / len(ra), sum(rb) / len(rb)
    cov = sum((x - ma) * (y - mb) for x, y in zip(ra, rb))
    va = sum((x - ma) ** 2 for x in ra)
    vb = sum((y - mb) ** 2 for y in rb)
    return cov / (va * vb) ** 0.5 if va > 0 and vb > 0 else float("nan")


def history(path):
    with open(path) as f:
        return [float(r["val_accuracy"]) for r in csv.DictReader(f, delimiter=";")]


def main():
    p = argparse.ArgumentParser()
    p.add_argument("dataset")
    p.add_argument("out")
    p.add_argument("--bin", default="build/bin")
    a = p.parse_args()
    os.makedirs(a.out, exist_ok=True)
    acc = {}  # setting -> list of histories
    for setting, extra in SETTINGS:
        acc[setting] = []
        for i, (net, flags) in enumerate(CONFIGS):
            model = os.path.join(a.out, f"{setting}-{i}.h5")
            csv_path = os.path.join(a.out, f"{setting}-{i}.history.csv")
            if not os.path.exists(csv_path):
                cmd = [os.path.join(a.bin, "cacc-train"), "--dataset", a.dataset, "--net", net,
                       "--epochs", str(LONG), "--patience", "0", "--seed", "1",
                       "--model", model] + extra + flags
                print(" ".join(cmd), file=sys.stderr, flush=True)
                subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL)
            h = history(csv_path)
            acc[setting].append(h)
            print(f"{setting} {i} {net} {' '.join(flags)}: " +
                  " ".join(f"{h[e - 1]:.3f}" for e in BUDGETS + [LONG]), flush=True)
    print("\n| setting | " + " | ".join(f"{e} vs {LONG} epochs" for e in BUDGETS) + " |")
    print("|---|" + "---|" * len(BUDGETS))
    for setting, hs in acc.items():
        longs = [h[LONG - 1] for h in hs]
        print(f"| {setting} | " +
              " | ".join(f"{spearman([h[e - 1] for h in hs], longs):.2f}" for e in BUDGETS) + " |")


if __name__ == "__main__":
    main()
