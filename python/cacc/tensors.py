"""Tensor files: the HDF5 tensor dataset cacc-dataset writes (docs/dataset-format.md) and the
tensor batches cacc-predict --raw reads (docs/model-format.md)."""
from __future__ import annotations

import os
from dataclasses import dataclass, field

import numpy as np

from ._files import open_h5, staged_h5

SPLITS = {"Train": 0, "Test": 1, "Predict": 2}


class TensorError(ValueError):
    """A tensor file cacc would refuse; the message names the file."""


@dataclass
class TensorDataset:
    x: np.ndarray  # float32 [N, H, W, C]
    y: np.ndarray  # uint8 [N]
    split: np.ndarray  # uint8 [N]: 0 Train, 1 Test, 2 Predict
    joint: np.ndarray  # int64 [N]; -1 a whole-arm window
    ms: np.ndarray  # int64 [N]: decision point
    log: np.ndarray  # int64 [N]: index into sources
    group: np.ndarray  # int64 [N]: the (log, time block) unit of grouped CV
    classes: list
    representation: str
    attrs: dict = field(default_factory=dict)  # preprocess, window_lead, sources, ...

    def select(self, split: str) -> "TensorDataset":
        keep = self.split == SPLITS[split]
        cols = {k: getattr(self, k)[keep] for k in ("x", "y", "split", "joint", "ms", "log", "group")}
        return TensorDataset(**cols, classes=self.classes, representation=self.representation,
                             attrs=self.attrs)


def _open(path):
    path = os.fspath(path)
    return path, open_h5(path, TensorError)


def read_dataset(path) -> TensorDataset:
    path, f = _open(path)
    with f:
        if f.attrs.get("format") != "cacc-tensor-dataset":
            raise TensorError(f"{path}: not a cacc tensor dataset")
        cols = {}
        for k, dt in (("x", np.float32), ("y", np.uint8), ("split", np.uint8),
                      ("joint", np.int64), ("ms", np.int64), ("log", np.int64),
                      ("group", np.int64)):
            if k not in f:
                raise TensorError(f"{path}: dataset /{k} is missing")
            cols[k] = np.asarray(f[k][()], dtype=dt)
        n = len(cols["x"])
        for k, v in cols.items():
            if len(v) != n:
                raise TensorError(f"{path}: /{k} has {len(v)} rows, /x has {n}")
        text = lambda v: v.decode() if isinstance(v, bytes) else v
        attrs = {k: (text(v) if not isinstance(v, np.ndarray) else [text(s) for s in v])
                 for k, v in f.attrs.items() if k not in ("format", "classes", "representation")}
        return TensorDataset(**cols, classes=[text(c) for c in f.attrs["classes"]],
                             representation=text(f.attrs["representation"]), attrs=attrs)


def read_batch(path, dataset: str = "x") -> np.ndarray:
    """An [N, H, W, C] (or [N, K]) float32 batch, as cacc-predict --raw reads it."""
    path, f = _open(path)
    with f:
        if dataset not in f:
            raise TensorError(f"{path}: dataset /{dataset} is missing")
        return np.asarray(f[dataset][()], dtype=np.float32)


def write_batch(path, x, dataset: str = "x", **others) -> None:
    """Writes a batch for cacc-predict --raw (and any other arrays beside it, e.g. y=...);
    refuses non-finite values, as cacc does. The file appears whole or not at all."""
    path = os.fspath(path)
    x = np.asarray(x, dtype=np.float32)
    if x.ndim not in (2, 4) or len(x) == 0:
        raise TensorError(f"{path}: a batch is [N, H, W, C] or [N, K], not {x.shape}")
    if not np.all(np.isfinite(x)):
        raise TensorError(f"{path}: the batch holds NaN or infinity")
    with staged_h5(path, TensorError) as f:
        f[dataset] = x
        for k, v in others.items():
            f[k] = np.asarray(v)
