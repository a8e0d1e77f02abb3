#!/usr/bin/env python3
"""Writes the reference fixtures the C++ tests compare against (run with Debian's python3-torch,
python3-h5py; the build and the tests never need them):

  <name>.model.h5   a model file (docs/model-format.md) with PyTorch-initialised weights and
                    random BatchNorm statistics
  <name>.io.h5      /x float32 [N, H, W, C] random inputs, /y PyTorch's outputs, and /logits
                    (the outputs before the final softmax) where the net ends in one

Each network is described once below as a layer list; the same list makes the PyTorch module,
the model file's topology string and its layer groups, so the C++ side loading the file is itself
a check that both sides agree on the canonical topology.

Usage: /usr/bin/python3 tests/reference/make_fixtures.py [OUT_DIR]
"""
import os
import sys

import h5py
import numpy as np
import torch
import torch.nn as nn

EPS = 1e-3  # Keras BatchNormalization default, as the thesis used


def thesis_family(f1, f2, f3, units, classes):
    layers = []
    for f, k, drop in ((f1, 5, None), (f1, 3, 0.2), (f2, 3, None), (f2, 3, 0.3),
                       (f3, 3, None), (f3, 3, 0.4)):
        layers += [("conv2d", f, k, "relu"), ("batchnorm",)]
        if drop is not None:
            layers += [("maxpool2d", 2), ("dropout", drop)]
    layers += [("flatten",), ("dense", units, "relu"), ("batchnorm",), ("dropout", 0.5),
               ("dense", classes, "linear"), ("softmax",)]
    return (32, 32, 3), layers


def profile_family(bins, channels, f1, f2, units, classes):
    return (1, bins, channels), [
        ("conv1d", f1, 5, "relu"), ("batchnorm",), ("maxpool1d", 2),
        ("conv1d", f2, 5, "relu"), ("batchnorm",), ("global_avg_max_pool",),
        ("dense", units, "relu"), ("dropout", 0.3), ("dense", classes, "linear"), ("softmax",)]


NETS = {
    "thesis_net": thesis_family(32, 64, 128, 128, 3) + (6,),
    "tuned_net": thesis_family(64, 64, 64, 64, 3) + (4,),
    # Odd shapes and every fusion the planner knows: channels that are no multiple of the SIMD
    # width, odd pooling sizes, BatchNorm folded into a conv, fused after a ReLU, standing alone,
    # and folded into the next dense layer's input; a standalone ReLU; a copying Flatten.
    "odd_net": ((28, 20, 1), [
        ("conv2d", 8, 3, "relu"), ("batchnorm",), ("maxpool2d", 2),
        ("conv2d", 12, 5, "linear"), ("batchnorm",), ("relu",), ("maxpool2d", 2),
        ("batchnorm",), ("relu",), ("conv2d", 20, 3, "relu"), ("maxpool2d", 2),
        ("flatten",), ("dense", 10, "relu"), ("batchnorm",), ("dropout", 0.25),
        ("dense", 5, "linear"), ("softmax",)], 5),
    # One layer (or two) at a time.
    "layer_conv3": ((7, 9, 5), [("conv2d", 6, 3, "linear")], 4),
    "layer_conv5_relu": ((6, 5, 3), [("conv2d", 20, 5, "relu")], 4),
    "layer_conv1": ((4, 3, 17), [("conv2d", 33, 1, "linear")], 4),
    "layer_dense": ((1, 1, 37), [("dense", 21, "relu")], 4),
    "layer_batchnorm": ((4, 5, 6), [("batchnorm",)], 4),
    "layer_maxpool": ((7, 9, 5), [("maxpool2d", 2)], 4),
    "layer_maxpool3": ((7, 9, 32), [("maxpool2d", 3)], 4),
    "layer_relu": ((3, 4, 5), [("relu",)], 4),
    "layer_flatten_dense": ((3, 3, 5), [("flatten",), ("dense", 4, "linear")], 4),
    "layer_softmax": ((1, 1, 7), [("softmax",)], 4),
    "layer_conv1d": ((1, 17, 3), [("conv1d", 8, 5, "relu")], 4),
    "layer_conv1d_k3": ((1, 9, 6), [("conv1d", 5, 3, "linear")], 4),
    "layer_maxpool1d": ((1, 13, 5), [("maxpool1d", 2)], 4),
    "layer_global_avg": ((1, 11, 6), [("global_avg_pool",)], 4),
    "layer_global_max": ((3, 4, 5), [("global_max_pool",)], 4),
    "layer_global_avg_max": ((1, 10, 9), [("global_avg_max_pool",)], 4),
    # The 1-D profile network (last, so the fixtures above keep their random draws).
    "profile_net": profile_family(129, 2, 16, 32, 32, 3) + (6,),
    "profile_abs_net": profile_family(129, 3, 16, 32, 32, 3) + (6,),
    "profile_arm_net": profile_family(129, 8, 32, 32, 32, 3) + (6,),
    "profile_arm_detrend_net": profile_family(129, 15, 32, 32, 32, 3) + (6,),
    # 3 x 3 convolutions the SIMD backends run as Winograd F(2 x 2, 3 x 3): channel counts that
    # are no multiple of the SIMD width (24 in, 40 out), tiles of 5 x 3, a fused BatchNorm; a
    # layer cut into three blocks of tile rows (12 x 12 x 128 in, 48 out) with a folded BatchNorm,
    # read through a dense layer (every output counts, the file stays small).
    "layer_conv3_winograd": ((6, 10, 20), [
        ("conv2d", 24, 3, "linear"), ("conv2d", 40, 3, "relu"), ("batchnorm",)], 4),
    "layer_conv3_winograd_blocks": ((12, 12, 128), [
        ("conv2d", 48, 3, "linear"), ("batchnorm",), ("flatten",), ("dense", 10, "linear")], 3),
}


def canonical(layer):
    kind = layer[0]
    if kind in ("conv2d", "conv1d"):
        return f"{kind}({layer[1]},{layer[2]},{layer[3]})"
    if kind == "dense":
        return f"dense({layer[1]},{layer[2]})"
    if kind in ("maxpool2d", "maxpool1d"):
        return f"{kind}({layer[1]})"
    if kind == "dropout":
        return f"dropout({layer[1]!r})"
    return kind


class ToNCHW(nn.Module):
    def forward(self, x):
        return x.permute(0, 3, 1, 2)


class GlobalPool(nn.Module):
    """Means and / or maxima over all pixels of each channel (NCHW in, N x C' out)."""

    def __init__(self, avg, mx):
        super().__init__()
        self.avg, self.mx = avg, mx

    def forward(self, x):
        parts = ([x.mean(dim=(2, 3))] if self.avg else []) + ([x.amax(dim=(2, 3))] if self.mx else [])
        return torch.cat(parts, dim=1)


class FlattenNHWC(nn.Module):
    """Keras flattens channels-last: (h, w, c) order."""

    def forward(self, x):
        return x.permute(0, 2, 3, 1).flatten(1) if x.dim() == 4 else x


def build(input_shape, layers, gen):
    """Returns (module, per-layer parameter dict in Keras layout) for NHWC input."""
    h, w, c = input_shape
    flat = h == 1 and w == 1
    mods = [ToNCHW()] + ([FlattenNHWC()] if flat else [])
    params = []
    for layer in layers:
        kind = layer[0]
        p = {}
        if kind == "conv2d":
            _, f, k, act = layer
            conv = nn.Conv2d(c, f, k, padding=k // 2)
            mods.append(conv)
            if act == "relu":
                mods.append(nn.ReLU())
            p["kernel"] = conv.weight.detach().permute(2, 3, 1, 0).numpy()  # [kh, kw, cin, cout]
            p["bias"] = conv.bias.detach().numpy()
            p["@activation"] = act
            c = f
        elif kind == "conv1d":
            _, f, k, act = layer
            assert h == 1
            conv = nn.Conv2d(c, f, (1, k), padding=(0, k // 2))
            mods.append(conv)
            if act == "relu":
                mods.append(nn.ReLU())
            p["kernel"] = conv.weight.detach()[:, :, 0, :].permute(2, 1, 0).numpy()  # [k, cin, cout]
            p["bias"] = conv.bias.detach().numpy()
            p["@activation"] = act
            c = f
        elif kind in ("global_avg_pool", "global_max_pool", "global_avg_max_pool"):
            avg, mx = kind != "global_max_pool", kind != "global_avg_pool"
            mods.append(GlobalPool(avg, mx))
            c, flat = c * (avg + mx), True
            h = w = 1
        elif kind == "dense":
            _, u, act = layer
            lin = nn.Linear(c if flat else h * w * c, u)
            mods.append(lin)
            if act == "relu":
                mods.append(nn.ReLU())
            p["kernel"] = lin.weight.detach().t().numpy()  # [in, out]
            p["bias"] = lin.bias.detach().numpy()
            p["@activation"] = act
            c, flat = u, True
        elif kind == "batchnorm":
            bn = (nn.BatchNorm1d if flat else nn.BatchNorm2d)(c, eps=EPS)
            with torch.no_grad():
                bn.weight.uniform_(0.5, 1.5, generator=gen)
                bn.bias.uniform_(-0.5, 0.5, generator=gen)
                bn.running_mean.uniform_(-0.5, 0.5, generator=gen)
                bn.running_var.uniform_(0.3, 2.0, generator=gen)
            mods.append(bn)
            p["gamma"] = bn.weight.detach().numpy()
            p["beta"] = bn.bias.detach().numpy()
            p["moving_mean"] = bn.running_mean.numpy()
            p["moving_variance"] = bn.running_var.numpy()
            p["@epsilon"] = EPS
        elif kind == "relu":
            mods.append(nn.ReLU())
        elif kind == "maxpool2d":
            mods.append(nn.MaxPool2d(layer[1]))
            h, w = h // layer[1], w // layer[1]
        elif kind == "maxpool1d":
            mods.append(nn.MaxPool2d((1, layer[1])))
            w = w // layer[1]
        elif kind == "dropout":
            mods.append(nn.Dropout(layer[1]))
        elif kind == "flatten":
            mods.append(FlattenNHWC())
            c, flat = h * w * c, True
            h = w = 1
        elif kind == "softmax":
            mods.append(nn.Softmax(dim=1))
        else:
            raise ValueError(kind)
        params.append((kind, p))
    if not flat:
        mods.append(FlattenNHWC())  # outputs compared channels-last
    return nn.Sequential(*mods).eval(), params, (h, w, c)


def write_model(path, input_shape, layers, params, classes):
    topo = "input({},{},{})".format(*input_shape) + "".join(";" + canonical(l) for l in layers)
    with h5py.File(path, "w") as f:
        f.attrs["format"] = "cacc-model"
        f.attrs["version"] = np.int64(1)
        f.attrs["topology"] = topo
        f.attrs["classes"] = classes
        f.attrs["input_shape"] = np.array(input_shape, dtype=np.int64)
        for i, (kind, p) in enumerate(params):
            g = f.create_group(f"layers/{i:02d}_{kind}")
            for k, v in p.items():
                if k.startswith("@"):
                    g.attrs[k[1:]] = v
                else:
                    g.create_dataset(k, data=np.asarray(v, dtype=np.float32))


def main():
    out = sys.argv[1] if len(sys.argv) > 1 else os.path.dirname(os.path.abspath(__file__))
    torch.manual_seed(20221)
    gen = torch.Generator().manual_seed(7)
    for name, (input_shape, layers, n) in NETS.items():
        net, params, out_shape = build(input_shape, layers, gen)
        x = torch.rand((n,) + tuple(input_shape), generator=gen)
        with torch.no_grad():
            y = net(x)
            logits = net[:-1](x) if layers[-1][0] == "softmax" else None
        outputs = out_shape[0] * out_shape[1] * out_shape[2]
        classes = [f"class{i}" for i in range(outputs)]
        if outputs == 3:
            classes = ["No Contact", "Contact", "Collision"]
        write_model(os.path.join(out, name + ".model.h5"), input_shape, layers, params, classes)
        with h5py.File(os.path.join(out, name + ".io.h5"), "w") as f:
            f["x"] = x.numpy().astype(np.float32)
            f["y"] = y.numpy().astype(np.float32)
            if logits is not None:
                f["logits"] = logits.numpy().astype(np.float32)
        print(f"{name}: {n} samples, outputs {tuple(y.shape)}")


if __name__ == "__main__":
    main()
