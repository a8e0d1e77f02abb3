"""cacc model files (docs/model-format.md) as numpy arrays: read, check, write.

A model is its input shape (H, W, C, channels-last), its layers in order (each a kind, the
topology piece's arguments and the arrays in Keras layout), its class names and the free metadata
(`operating_point`, `representation`, `preprocess`, `window_lead`, ...). The topology string is
derived from the layers, so a model this module writes always agrees with itself; the C++ loader
still checks it against the compiled network.
"""
from __future__ import annotations

import os
import re
from dataclasses import dataclass, field

import numpy as np

from ._files import open_h5, staged_h5

FORMAT = "cacc-model"
VERSION = 1

# kind -> names of the piece's arguments, in order (docs/model-format.md, "Topology string").
ARGS = {
    "conv2d": ("filters", "kernel", "activation"),
    "conv1d": ("filters", "kernel", "activation"),
    "dense": ("units", "activation"),
    "batchnorm": (),
    "relu": (),
    "maxpool2d": ("window",),
    "maxpool1d": ("window",),
    "global_avg_pool": (),
    "global_max_pool": (),
    "global_avg_max_pool": (),
    "dropout": ("rate",),
    "flatten": (),
    "softmax": (),
}
ACTIVATIONS = ("relu", "linear")
MIN_WINDOW_SAMPLES, MAX_WINDOW_SAMPLES = 8, 128  # dsp::min_window_samples, max_window_samples
BN_ARRAYS = ("gamma", "beta", "moving_mean", "moving_variance")


class ModelError(ValueError):
    """A model file or description that cacc would refuse; the message names the file."""


def rate_string(rate: float) -> str:
    """A dropout rate as the topology writes it: the shortest decimal of the float32 value."""
    return np.format_float_positional(np.float32(rate), trim="-")


@dataclass
class Layer:
    kind: str
    args: tuple = ()
    arrays: dict = field(default_factory=dict)  # name -> float32 array, Keras layout
    epsilon: float | None = None  # batchnorm only

    @property
    def activation(self) -> str | None:
        return self.args[-1] if self.kind in ("conv2d", "conv1d", "dense") else None

    def piece(self) -> str:
        if not self.args:
            return self.kind
        if self.kind == "dropout":
            return f"dropout({rate_string(self.args[0])})"
        return f"{self.kind}({','.join(str(a) for a in self.args)})"


@dataclass
class Model:
    input_shape: tuple  # (H, W, C)
    layers: list
    classes: list
    metadata: dict = field(default_factory=dict)  # every other root attribute, as strings
    # An ensemble's other networks (lists of Layer of the same topology, members 2..K, in
    # /members/NN/layers); cacc averages the members' probabilities. Empty: one network.
    members: list = field(default_factory=list)

    @property
    def topology(self) -> str:
        h, w, c = self.input_shape
        return ";".join([f"input({h},{w},{c})"] + [l.piece() for l in self.layers])

    @property
    def operating_point(self) -> dict | None:
        """The real-time loop's operating point stored with the model, parsed, or None."""
        text = self.metadata.get("operating_point")
        return None if text is None else parse_operating_point(text)

    def output_shape(self) -> tuple:
        return shapes(self.input_shape, self.layers)[-1]


def parse_operating_point(text: str, where: str = "model") -> dict:
    """The operating point's entries, checked as the C++ loader checks them
    (cacc/realtime/operating_point.hpp): a probability in [0, 1], confirmations in 1..100000, a
    hold in 0..100000000 ms."""
    keys = {"collision_probability": float, "confirm_contact": int, "confirm_collision": int,
            "hold_ms": int}
    out = {}
    for part in text.split(";"):
        k, sep, v = part.partition("=")
        if not sep or k not in keys or k in out:
            raise ModelError(f"{where}: operating_point {text!r}: bad or repeated entry {part!r}")
        try:
            out[k] = keys[k](v)
        except ValueError:
            raise ModelError(f"{where}: operating_point {text!r}: {k} {v!r} is not "
                             f"{'a number' if keys[k] is float else 'an integer'}") from None
    p = out.get("collision_probability", 0.0)
    if not 0.0 <= p <= 1.0:  # (NaN fails too)
        raise ModelError(f"{where}: operating_point: collision_probability {p} is not in [0, 1]")
    for k in ("confirm_contact", "confirm_collision"):
        if k in out and not 1 <= out[k] <= 100000:
            raise ModelError(f"{where}: operating_point: {k} {out[k]} is not in 1..100000")
    if "hold_ms" in out and not 0 <= out["hold_ms"] <= 100000000:
        raise ModelError(f"{where}: operating_point: hold_ms {out['hold_ms']} is not in "
                         "0..100000000")
    return out


def _integer(text: str, what: str) -> int:
    try:
        return int(text)
    except ValueError:
        raise ModelError(f"{what} {text!r} is not an integer") from None


def check_metadata(meta: dict, where: str = "model") -> None:
    """Refuses the recipe entries the C++ loader refuses (cacc/realtime/recipe.hpp, recipe_of):
    a rate windows are not cut at, a window of other than 8 to 128 samples, a window lead outside
    [0, window_ms) or between samples, a bad operating point, joint
    ids that are no integers in 0..1000000 or repeat."""
    period = 1
    if "sample_rate_hz" in meta:
        try:
            rate = float(meta["sample_rate_hz"])
        except ValueError:
            raise ModelError(f"{where}: sample_rate_hz {meta['sample_rate_hz']!r} is not a "
                             "number") from None
        p = 1000.0 / rate if rate > 0 and np.isfinite(rate) else 0.0
        if not (p >= 1 and abs(p - round(p)) <= 1e-9 * p and 100 % round(p) == 0):
            raise ModelError(f"{where}: sample_rate_hz {meta['sample_rate_hz']} is no rate cacc "
                             "cuts windows at (1000, 500, 250, 200, 100 Hz, ...)")
        period = round(p)
    span = 100  # window_ms (dsp::window_ms), written only when it is not 100
    if "window_ms" in meta:
        span = _integer(meta["window_ms"], f"{where}: window_ms")
        samples = span // period if span % period == 0 else 0
        if span != 100 and not MIN_WINDOW_SAMPLES <= samples <= MAX_WINDOW_SAMPLES:
            raise ModelError(f"{where}: a window of {span} ms is not {MIN_WINDOW_SAMPLES} to "
                             f"{MAX_WINDOW_SAMPLES} samples at {1000 // period} Hz")
    if "window_lead" in meta:
        lead = _integer(meta["window_lead"], f"{where}: window_lead")
        if not 0 <= lead < span or lead % period:
            raise ModelError(f"{where}: window_lead {lead} is not a whole number of samples "
                             f"in [0, {span})")
    if "operating_point" in meta:
        parse_operating_point(meta["operating_point"], where)
    if "joint_ids" in meta:
        ids = [_integer(t, f"{where}: joint_ids: joint id") for t in meta["joint_ids"].split()]
        if not ids:
            raise ModelError(f"{where}: joint_ids is empty")
        for i, v in enumerate(ids):
            if not 0 <= v <= 1000000:
                raise ModelError(f"{where}: joint_ids: joint id {v} is not in 0..1000000")
            if v in ids[:i]:
                raise ModelError(f"{where}: joint_ids: joint id {v} appears twice")


def parse_topology(text: str) -> tuple[tuple, list]:
    """'input(H,W,C);piece;...' -> ((H, W, C), [(kind, args), ...]); refuses unknown pieces."""
    pieces = text.split(";")
    m = re.fullmatch(r"input\((\d+),(\d+),(\d+)\)", pieces[0])
    if not m:
        raise ModelError(f"topology {text!r}: does not start with input(H,W,C)")
    input_shape = tuple(int(g) for g in m.groups())
    out = []
    for p in pieces[1:]:
        m = re.fullmatch(r"([a-z_0-9]+)(?:\(([^)]*)\))?", p)
        if not m or m.group(1) not in ARGS:
            raise ModelError(f"topology: unknown layer {p!r}")
        kind, names = m.group(1), ARGS[m.group(1)]
        raw = m.group(2).split(",") if m.group(2) else []
        if len(raw) != len(names):
            raise ModelError(f"topology: {p!r} needs {len(names)} arguments")
        args = []
        for n, v in zip(names, raw):
            if n == "activation":
                if v not in ACTIVATIONS:
                    raise ModelError(f"topology: {p!r}: activation {v!r}")
                args.append(v)
            elif n == "rate":
                args.append(float(v))
            else:
                args.append(int(v))
        out.append((kind, tuple(args)))
    return input_shape, out


def shapes(input_shape, layers) -> list:
    """Each layer's output shape (H, W, C), as the C++ side derives them; refuses what it would."""
    h, w, c = input_shape
    out = []
    for l in layers:
        k = l.kind
        if k == "conv2d":
            c = l.args[0]
        elif k == "conv1d":
            if h != 1:
                raise ModelError(f"conv1d needs a 1 x W x C input, not {h} x {w} x {c}")
            c = l.args[0]
        elif k == "dense":
            c, h, w = l.args[0], 1, 1
        elif k == "maxpool2d":
            h, w = h // l.args[0], w // l.args[0]
        elif k == "maxpool1d":
            w = w // l.args[0]
        elif k in ("global_avg_pool", "global_max_pool"):
            h = w = 1
        elif k == "global_avg_max_pool":
            h, w, c = 1, 1, 2 * c
        elif k == "flatten":
            h, w, c = 1, 1, h * w * c
        out.append((h, w, c))
    return out


def expected_arrays(layer, in_shape) -> dict:
    """name -> shape of the arrays a layer's group holds."""
    h, w, c = in_shape
    if layer.kind == "conv2d":
        return {"kernel": (layer.args[1], layer.args[1], c, layer.args[0]), "bias": (layer.args[0],)}
    if layer.kind == "conv1d":
        return {"kernel": (layer.args[1], c, layer.args[0]), "bias": (layer.args[0],)}
    if layer.kind == "dense":
        return {"kernel": (h * w * c, layer.args[0]), "bias": (layer.args[0],)}
    if layer.kind == "batchnorm":
        return {n: (c,) for n in BN_ARRAYS}
    return {}


def check(model: Model, where: str = "model") -> None:
    """Refuses a model the C++ loader would refuse for its own reasons (shapes, NaN, classes)."""
    ins = [tuple(model.input_shape)] + shapes(model.input_shape, model.layers)[:-1]
    for i, (l, s) in enumerate(zip(model.layers, ins)):
        want = expected_arrays(l, s)
        if set(l.arrays) != set(want):
            raise ModelError(f"{where}: layer {i} ({l.kind}) has arrays {sorted(l.arrays)}, "
                             f"expected {sorted(want)}")
        for n, shape in want.items():
            a = np.asarray(l.arrays[n])
            if a.shape != shape:
                raise ModelError(f"{where}: layer {i} ({l.kind}) {n} has shape {a.shape}, "
                                 f"expected {shape}")
            if not np.all(np.isfinite(a)):
                raise ModelError(f"{where}: layer {i} ({l.kind}) {n} holds NaN or infinity")
            if np.any(np.abs(a) > np.finfo(np.float32).max):  # stored as float32: infinity
                raise ModelError(f"{where}: layer {i} ({l.kind}) {n} holds a value beyond "
                                 "float32's range")
        if l.kind == "batchnorm" and "moving_variance" in l.arrays and np.any(
                np.asarray(l.arrays["moving_variance"]) < 0):
            raise ModelError(f"{where}: layer {i} (batchnorm) moving_variance holds a negative "
                             "value")
        if l.kind == "batchnorm" and l.epsilon is None:
            raise ModelError(f"{where}: layer {i} (batchnorm) has no epsilon")
        if l.kind == "batchnorm" and not (np.isfinite(l.epsilon) and l.epsilon > 0):
            raise ModelError(f"{where}: layer {i} (batchnorm) epsilon {l.epsilon} is not above 0")
    if len(model.members) + 1 > MAX_ENSEMBLE:
        raise ModelError(f"{where}: {len(model.members) + 1} networks, at most {MAX_ENSEMBLE}")
    for m, layers in enumerate(model.members, start=2):
        if [l.piece() for l in layers] != [l.piece() for l in model.layers]:
            raise ModelError(f"{where}: ensemble member {m} has another topology")
        check(Model(model.input_shape, layers, model.classes), f"{where}: member {m}")
    h, w, c = model.output_shape()
    if len(model.classes) != h * w * c:
        raise ModelError(f"{where}: {len(model.classes)} classes for {h * w * c} outputs")
    check_metadata(model.metadata, where)


def _text(v) -> str:
    return v.decode() if isinstance(v, bytes) else str(v)


MAX_ENSEMBLE = 64  # the most networks one model file holds (cacc::io::max_ensemble)


def _read_layers(f, group, pieces, path) -> list:
    layers = []
    for i, (kind, args) in enumerate(pieces):
        name = f"{group}/{i:02d}_{kind}"
        if name not in f:
            raise ModelError(f"{path}: group /{name} is missing")
        g = f[name]
        layer = Layer(kind, args)
        for n, d in g.items():
            layer.arrays[n] = np.asarray(d[()], dtype=np.float32)
        if layer.activation is not None and _text(g.attrs.get("activation", "")) != args[-1]:
            raise ModelError(f"{path}: /{name} activation {g.attrs.get('activation')!r}, "
                             f"topology says {args[-1]!r}")
        if kind == "batchnorm" and "epsilon" in g.attrs:
            layer.epsilon = float(g.attrs["epsilon"])
        layers.append(layer)
    return layers


def load_model(path) -> Model:
    """Reads a cacc model file, refusing (ModelError naming the file) what cacc would refuse."""
    path = os.fspath(path)
    try:
        return _load_model(path)
    except ModelError:
        raise
    except (ValueError, TypeError, KeyError, AttributeError, IndexError, OSError) as e:
        # an attribute of the wrong type or shape, a dataset where a group belongs, ...
        raise ModelError(f"{path}: not a model cacc reads ({type(e).__name__}: {e})") from None


def _load_model(path: str) -> Model:
    with open_h5(path, ModelError, "model file") as f:
        a = f.attrs
        if _text(a.get("format", "")) != FORMAT:
            raise ModelError(f"{path}: not a cacc model (format {a.get('format')!r})")
        if int(a.get("version", -1)) != VERSION:
            raise ModelError(f"{path}: model format version {a.get('version')}, expected {VERSION}")
        for k in ("topology", "classes", "input_shape"):
            if k not in a:
                raise ModelError(f"{path}: attribute {k!r} is missing")
        input_shape, pieces = parse_topology(_text(a["topology"]))
        if tuple(int(v) for v in a["input_shape"]) != input_shape:
            raise ModelError(f"{path}: input_shape {list(a['input_shape'])} does not match the "
                             f"topology's {input_shape}")
        k = int(a.get("ensemble", 1))
        if not 1 <= k <= MAX_ENSEMBLE:
            raise ModelError(f"{path}: ensemble must be one integer in 1..{MAX_ENSEMBLE}")
        layers = _read_layers(f, "layers", pieces, path)
        members = [_read_layers(f, f"members/{m:02d}/layers", pieces, path) for m in range(1, k)]
        meta = {k: _text(v) for k, v in a.items()
                if k not in ("format", "version", "topology", "classes", "input_shape", "ensemble")}
        model = Model(input_shape, layers, [_text(c) for c in a["classes"]], meta, members)
    check(model, path)
    return model


def save_model(model: Model, path) -> None:
    """Writes a model file the C++ loader reads; the file appears whole or not at all (written
    next to the target and renamed)."""
    path = os.fspath(path)
    check(model, path)
    with staged_h5(path, ModelError) as f:
        f.attrs["format"] = FORMAT
        f.attrs["version"] = np.int64(VERSION)
        f.attrs["topology"] = model.topology
        f.attrs["classes"] = list(model.classes)
        f.attrs["input_shape"] = np.array(model.input_shape, dtype=np.int64)
        for k, v in model.metadata.items():
            f.attrs[k] = str(v)
        if model.members:
            f.attrs["ensemble"] = np.int64(1 + len(model.members))
        groups = ["layers"] + [f"members/{m:02d}/layers" for m in range(1, 1 + len(model.members))]
        for group, layers in zip(groups, [model.layers] + list(model.members)):
            f.create_group(group)
            for i, l in enumerate(layers):
                g = f.create_group(f"{group}/{i:02d}_{l.kind}")
                for n, v in l.arrays.items():
                    g.create_dataset(n, data=np.asarray(v, dtype=np.float32))
                if l.activation is not None:
                    g.attrs["activation"] = l.activation
                if l.kind == "batchnorm":
                    g.attrs["epsilon"] = np.float32(l.epsilon)
