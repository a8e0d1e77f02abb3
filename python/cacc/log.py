"""Torque logs (docs/log-format.md): read and write the layout cacc-simulate writes and every cacc
app reads with --log."""
from __future__ import annotations

import os
from dataclasses import dataclass, field

import h5py
import numpy as np

from ._files import open_h5, staged_h5

EVENT_DTYPE = np.dtype([("start_ms", "<i8"), ("end_ms", "<i8"), ("class", "u1"), ("link", "<i4"),
                        ("peak_force_n", "<f8"), ("description", h5py.string_dtype())])


class LogError(ValueError):
    """A log cacc would refuse; the message names the file."""


@dataclass
class Log:
    tau_ext: np.ndarray  # float64 [N, J], Nm
    time_ms: np.ndarray  # int64 [N], strictly increasing
    sample_rate_hz: float = 1000.0
    joint_ids: np.ndarray | None = None  # int64 [J]; None: 0..J-1
    joint_names: list | None = None
    label: np.ndarray | None = None  # uint8 [N]: 0 No Contact, 1 Contact, 2 Collision, 3 both
    joint_label: np.ndarray | None = None  # uint8 [N, J]
    q: np.ndarray | None = None  # float64 [N, J], rad
    qd: np.ndarray | None = None  # float64 [N, J], rad/s
    events: np.ndarray | None = None  # structured array of EVENT_DTYPE
    extra: dict = field(default_factory=dict)

    @property
    def samples(self) -> int:
        return self.tau_ext.shape[0]

    @property
    def joints(self) -> int:
        return self.tau_ext.shape[1]


def _check(log: Log, where: str) -> None:
    tau = log.tau_ext
    if tau.ndim != 2 or tau.shape[0] == 0 or tau.shape[1] == 0:
        raise LogError(f"{where}: tau_ext must be a non-empty [samples, joints] array, "
                       f"not {tau.shape}")
    n, j = tau.shape
    if log.time_ms.shape != (n,):
        raise LogError(f"{where}: time_ms has shape {log.time_ms.shape}, expected ({n},)")
    if n > 1 and np.any(np.diff(log.time_ms) <= 0):
        i = int(np.argmax(np.diff(log.time_ms) <= 0)) + 1
        raise LogError(f"{where}: time_ms is not strictly increasing at sample {i}")
    if not (np.isfinite(log.sample_rate_hz) and log.sample_rate_hz > 0):
        raise LogError(f"{where}: sample_rate_hz {log.sample_rate_hz} is not a positive rate")
    for name in ("label", "joint_label", "q", "qd"):
        v = getattr(log, name)
        want = (n,) if name == "label" else (n, j)
        if v is not None and np.shape(v) != want:
            raise LogError(f"{where}: {name} has shape {np.shape(v)}, expected {want}")
    for name in ("label", "joint_label"):
        v = getattr(log, name)
        if v is not None and np.any(np.asarray(v) > 3):
            raise LogError(f"{where}: {name} holds a class outside 0-3")
    if log.joint_ids is not None and len(log.joint_ids) != j:
        raise LogError(f"{where}: {len(log.joint_ids)} joint_ids for {j} columns")
    if log.joint_names is not None and len(log.joint_names) != j:
        raise LogError(f"{where}: {len(log.joint_names)} joint_names for {j} columns")


def _whole(v, dtype, name: str, where: str, classes: bool = False):
    """v as dtype, refused (naming `where`) unless every value is a whole number that fits: a
    label 256 or 2.5 is not silently stored as 0 or 2, a time stamp 0.5 ms not as 0."""
    if v is None:
        return None
    a = np.asarray(v)
    if a.dtype.kind not in "biuf":
        raise LogError(f"{where}: {name} is not numeric ({a.dtype})")
    if a.dtype.kind == "f" and a.size and (not np.all(np.isfinite(a)) or np.any(a != np.round(a))):
        raise LogError(f"{where}: {name} holds a value that is not a whole number")
    if classes and a.size and (a.min() < 0 or a.max() > 3):
        raise LogError(f"{where}: {name} holds a class outside 0-3")
    info = np.iinfo(dtype)
    if a.size and (a.min() < info.min or a.max() > info.max):
        raise LogError(f"{where}: {name} holds a value outside {np.dtype(dtype).name}")
    return a.astype(dtype)


def read_log(path, signal: str = "tau_ext") -> Log:
    """Reads a log; `signal` is the [samples, joints] dataset to read as the torques (a lab's own
    layout, as the apps' --signal). NaN is kept (the apps refuse or hold it: --hold-nan)."""
    path = os.fspath(path)
    try:
        return _read_log(path, signal)
    except LogError:
        raise
    except (ValueError, TypeError, KeyError, AttributeError, IndexError, OSError) as e:
        # an attribute of the wrong type or shape, a group where a dataset belongs, ...
        raise LogError(f"{path}: not a log cacc reads ({type(e).__name__}: {e})") from None


def _read_log(path: str, signal: str) -> Log:
    with open_h5(path, LogError, "log file") as f:
        if signal not in f:
            raise LogError(f"{path}: dataset /{signal} is missing")
        d = f[signal]
        tau = np.asarray(d[()], dtype=np.float64)
        if tau.ndim != 2:
            raise LogError(f"{path}: /{signal} is {tau.ndim}-D, expected [samples, joints]")
        rate = float(d.attrs.get("sample_rate_hz", 1000.0))
        ids = np.asarray(d.attrs["joint_ids"], dtype=np.int64) if "joint_ids" in d.attrs else None
        names = ([n.decode() if isinstance(n, bytes) else str(n) for n in d.attrs["joint_names"]]
                 if "joint_names" in d.attrs else None)
        if "time_ms" in f:
            t = np.asarray(f["time_ms"][()], dtype=np.int64)
        else:
            t = np.round(np.arange(tau.shape[0]) * 1000.0 / rate).astype(np.int64)
        get = lambda k, dt: np.asarray(f[k][()], dtype=dt) if k in f else None
        # labels as stored, so that a value a uint8 cannot hold is refused, not wrapped
        lab = lambda k: _whole(f[k][()], np.uint8, k, path, classes=True) if k in f else None
        log = Log(tau, t, rate, ids, names, lab("label"), lab("joint_label"),
                  get("q", np.float64), get("qd", np.float64),
                  np.asarray(f["events"][()]) if "events" in f else None)
    _check(log, path)
    return log


def write_log(path, tau_ext, time_ms=None, sample_rate_hz: float = 1000.0, joint_ids=None,
              joint_names=None, label=None, joint_label=None, q=None, qd=None, events=None) -> Log:
    """Writes a log cacc's apps read; returns it. `time_ms` defaults to i * 1000 / rate;
    `events` is a sequence of (start_ms, end_ms, class, link, peak_force_n, description) or a
    structured array of EVENT_DTYPE. The file appears whole or not at all."""
    path = os.fspath(path)
    tau = np.asarray(tau_ext, dtype=np.float64)
    if time_ms is None:
        time_ms = np.round(np.arange(len(tau)) * 1000.0 / sample_rate_hz)
    arr = lambda v, dt: None if v is None else np.asarray(v, dtype=dt)
    ev = None if events is None else np.array([tuple(e) for e in events], dtype=EVENT_DTYPE)
    log = Log(tau, _whole(time_ms, np.int64, "time_ms", path), float(sample_rate_hz),
              _whole(joint_ids, np.int64, "joint_ids", path),
              None if joint_names is None else list(joint_names),
              _whole(label, np.uint8, "label", path, classes=True),
              _whole(joint_label, np.uint8, "joint_label", path, classes=True),
              arr(q, np.float64), arr(qd, np.float64), ev)
    _check(log, path)
    with staged_h5(path, LogError) as f:
        d = f.create_dataset("tau_ext", data=log.tau_ext)
        d.attrs["sample_rate_hz"] = log.sample_rate_hz
        ids = log.joint_ids if log.joint_ids is not None else np.arange(log.joints)
        d.attrs["joint_ids"] = np.asarray(ids, dtype=np.int64)
        d.attrs["joint_names"] = (log.joint_names if log.joint_names is not None
                                  else [f"joint_{i}" for i in ids])
        d.attrs["unit"] = "Nm"
        f["time_ms"] = log.time_ms
        for k in ("label", "joint_label", "q", "qd"):
            if getattr(log, k) is not None:
                f[k] = getattr(log, k)
        if log.events is not None:
            f["events"] = log.events
    return log
