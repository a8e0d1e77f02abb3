#!/usr/bin/env python3
"""Train a network in PyTorch on a cacc tensor dataset and hand it to cacc.

    cacc-simulate --seed 11 --out sim.h5
    cacc-dataset --logs sim.h5 --out data.h5 --representation profile --stride 10
    PYTHONPATH=python python3 python/examples/train_in_pytorch.py --dataset data.h5 --model m.h5
    cacc-evaluate --model m.h5 --dataset data.h5          # the same Test accuracy, in C++
    cacc-predict --model m.h5 --input sim.h5 --joint 3    # or any app that takes a model

The network is ProfileNet's shape (docs/models.md) written with PyTorch's own 1-D layers; cacc
compiles that topology, so the file runs in every app, the real-time loop and cacc-export.
"""
import argparse

import numpy as np
import torch
import torch.nn as nn

import cacc


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--dataset", required=True, help="cacc-dataset's .h5 (a profile representation)")
    ap.add_argument("--model", required=True, help="the cacc model file to write")
    ap.add_argument("--epochs", type=int, default=5)
    ap.add_argument("--seed", type=int, default=1)
    a = ap.parse_args()
    torch.manual_seed(a.seed)

    data = cacc.read_dataset(a.dataset)
    if data.representation != "profile":
        ap.error(f"--dataset {a.dataset}: representation {data.representation}, expected profile")
    train, test = data.select("Train"), data.select("Test")
    # cacc's tensors are channels-last [N, 1, 129, C]; PyTorch's 1-D layers take [N, C, 129].
    as_torch = lambda x: torch.from_numpy(np.ascontiguousarray(x[:, 0].transpose(0, 2, 1)))
    x, y = as_torch(train.x), torch.from_numpy(train.y.astype(np.int64))
    channels = x.shape[1]
    net = nn.Sequential(
        nn.Conv1d(channels, 16, 5, padding=2), nn.ReLU(), nn.BatchNorm1d(16, eps=1e-3),
        nn.MaxPool1d(2), nn.Conv1d(16, 32, 5, padding=2), nn.ReLU(), nn.BatchNorm1d(32, eps=1e-3),
        cacc.GlobalAvgMaxPool(), nn.Linear(64, 32), nn.ReLU(), nn.Dropout(0.3),
        nn.Linear(32, len(data.classes)))
    opt = torch.optim.Adam(net.parameters(), 1e-3)
    for epoch in range(a.epochs):
        net.train()
        order = torch.randperm(len(x))
        for i in range(0, len(x), 32):
            b = order[i:i + 32]
            opt.zero_grad()
            nn.functional.cross_entropy(net(x[b]), y[b]).backward()
            opt.step()
        print(f"epoch {epoch + 1}/{a.epochs}", flush=True)

    net = nn.Sequential(*net, nn.Softmax(dim=1)).eval()  # cacc's networks end in softmax
    meta = {k: str(data.attrs[k]) for k in ("preprocess", "window_lead") if k in data.attrs}
    meta.update(representation=data.representation, trained_with="PyTorch " + torch.__version__,
                trained_on=a.dataset)
    cacc.save_model(cacc.from_torch(net, (channels, 129), data.classes, meta), a.model)
    if len(test.x):
        with torch.no_grad():
            predicted = net(as_torch(test.x)).argmax(1).numpy()
        print(f"test accuracy {np.mean(predicted == test.y):.4f} ({len(test.y)} windows)")
    print(f"wrote {a.model}")


if __name__ == "__main__":
    main()
