"""PyTorch <-> cacc models: `from_torch` converts an `nn.Sequential` of the layers cacc runs into a
cacc `Model` (save it with `cacc.save_model`); `to_torch` makes the PyTorch module of a cacc model,
for inspection or fine-tuning.

PyTorch modules take channels-first input: (N, C, H, W) for a 2-D network, (N, C, W) for a 1-D one
(cacc's 1 x W x C), (N, K) for a flat one; cacc's tensors are channels-last ((N, H, W, C):
`channels_last` converts). What converts (stride 1, `same` padding with odd kernels, pooling with
stride = window, no dilation or groups):

| PyTorch | cacc piece |
|---|---|
| Conv2d (+ ReLU) | conv2d(f,k,linear|relu); on a 1 x W input a (1, k) kernel is conv1d |
| Conv1d (+ ReLU) | conv1d(f,k,linear|relu) |
| Linear (+ ReLU) | dense(u,linear|relu) |
| BatchNorm1d, BatchNorm2d (eval statistics) | batchnorm |
| ReLU (not after a conv or linear) | relu |
| MaxPool2d, MaxPool1d | maxpool2d(w), maxpool1d(w) |
| AdaptiveAvgPool1d/2d(1), AdaptiveMaxPool1d/2d(1) | global_avg_pool, global_max_pool |
| cacc.torch_io.GlobalAvgMaxPool | global_avg_max_pool |
| Dropout | dropout(p) |
| Flatten | flatten (PyTorch flattens (c, h, w), cacc (h, w, c): the next layer's rows are reordered) |
| Softmax(dim=1) | softmax |
| Identity, Sequential | (walked through) |
"""
from __future__ import annotations

import numpy as np

from .model import Layer, Model, ModelError


def _torch():
    try:
        import torch
        import torch.nn as nn
    except ImportError as e:  # pragma: no cover - depends on the machine
        raise ImportError("cacc.from_torch / to_torch need PyTorch (python3-torch)") from e
    return torch, nn


def _global_avg_max_pool():
    torch, nn = _torch()

    class GlobalAvgMaxPool(nn.Module):
        """Per-channel mean and maximum over all positions, concatenated (means first): cacc's
        global_avg_max_pool. (N, C, ...) -> (N, 2C)."""

        def forward(self, x):
            dims = tuple(range(2, x.dim()))
            return torch.cat([x.mean(dim=dims), x.amax(dim=dims)], dim=1)

    return GlobalAvgMaxPool


_GAMP = None


def GlobalAvgMaxPool():
    """The module cacc's global_avg_max_pool converts to and from."""
    global _GAMP
    if _GAMP is None:
        _GAMP = _global_avg_max_pool()
    return _GAMP()


def channels_last(x):
    """A channels-first batch (N, C, H, W) or (N, C, W) as cacc's (N, H, W, C) / (N, 1, W, C)."""
    x = np.asarray(x)
    if x.ndim == 4:
        return np.ascontiguousarray(x.transpose(0, 2, 3, 1))
    if x.ndim == 3:
        return np.ascontiguousarray(x.transpose(0, 2, 1)[:, None])
    return x


def _flatten_order(h, w, c):
    """perm[i] = the PyTorch (c, h, w) index of cacc's (h, w, c) index i."""
    y, x, ch = np.meshgrid(np.arange(h), np.arange(w), np.arange(c), indexing="ij")
    return (ch * h * w + y * w + x).reshape(-1)


def _np(t):
    return t.detach().cpu().numpy().astype(np.float32)


def _leaves(module):
    _, nn = _torch()
    for m in module.children() if isinstance(module, nn.Sequential) else [module]:
        if isinstance(m, nn.Sequential):
            yield from _leaves(m)
        else:
            yield m


def _pair(v):
    return tuple(v) if isinstance(v, (tuple, list)) else (v, v)


def from_torch(module, input_shape, classes=None, metadata=None) -> Model:
    """Converts `module` (an nn.Sequential, in eval semantics) for per-sample input of PyTorch shape
    `input_shape`: (C, H, W), (C, W) or (K,). Raises ModelError naming the layer it cannot convert.
    `classes` default to No Contact / Contact / Collision for 3 outputs, class0.. otherwise."""
    torch, nn = _torch()
    shape = tuple(int(v) for v in input_shape)
    if len(shape) == 3:
        c, h, w = shape
        one_d = False
    elif len(shape) == 2:
        (c, w), h, one_d = shape, 1, True
    elif len(shape) == 1:
        c, h, w, one_d = shape[0], 1, 1, False
    else:
        raise ModelError(f"input_shape {input_shape}: expected (C, H, W), (C, W) or (K,)")
    cacc_input = (h, w, c)
    layers = []
    perm = None  # the pending (c, h, w) -> (h, w, c) feature order after a Flatten
    flat = h == 1 and w == 1

    def fail(i, m, why):
        raise ModelError(f"layer {i} ({type(m).__name__}): {why}")

    def conv_checks(i, m, k):
        if any(s != 1 for s in _pair(m.stride)) or any(d != 1 for d in _pair(m.dilation)):
            fail(i, m, "cacc convolutions have stride 1 and no dilation")
        if m.groups != 1 or m.padding_mode != "zeros":
            fail(i, m, "cacc convolutions have groups=1 and zero padding")
        pad = m.padding if isinstance(m.padding, str) else _pair(m.padding)
        want = tuple(kk // 2 for kk in k)
        if pad != "same" and tuple(pad) != want[-len(pad):]:
            fail(i, m, f"padding {m.padding} is not 'same' ({want})")
        if any(kk % 2 == 0 for kk in k):
            fail(i, m, "cacc's 'same' convolutions need odd kernels")

    def bias(m, n):
        return _np(m.bias) if m.bias is not None else np.zeros(n, np.float32)

    leaves = list(_leaves(module))
    for i, m in enumerate(leaves):
        if isinstance(m, (nn.Identity,)):
            continue
        if type(m).__name__ == "ChannelsLastFlatten":  # to_torch's last step: cacc's own order
            if i != len(leaves) - 1:
                fail(i, m, "converts only as the last layer")
            continue
        if isinstance(m, nn.Conv2d):
            kh, kw = _pair(m.kernel_size)
            if m.in_channels != c:
                fail(i, m, f"{m.in_channels} input channels, the input has {c}")
            conv_checks(i, m, (kh, kw))
            if h == 1 and kh == 1 and not flat:
                kernel = _np(m.weight)[:, :, 0, :].transpose(2, 1, 0)
                layers.append(Layer("conv1d", (m.out_channels, kw, "linear"),
                                    {"kernel": kernel, "bias": bias(m, m.out_channels)}))
            elif kh == kw and not one_d:
                layers.append(Layer("conv2d", (m.out_channels, kh, "linear"),
                                    {"kernel": _np(m.weight).transpose(2, 3, 1, 0),
                                     "bias": bias(m, m.out_channels)}))
            else:
                fail(i, m, f"kernel {(kh, kw)}: cacc's conv2d is square (or 1 x k on 1 x W)")
            c = m.out_channels
        elif isinstance(m, nn.Conv1d):
            (k,) = _pair(m.kernel_size)[:1]
            if not one_d or h != 1:
                fail(i, m, "Conv1d needs a (C, W) input")
            if m.in_channels != c:
                fail(i, m, f"{m.in_channels} input channels, the input has {c}")
            conv_checks(i, m, (k,))
            layers.append(Layer("conv1d", (m.out_channels, k, "linear"),
                                {"kernel": _np(m.weight).transpose(2, 1, 0),
                                 "bias": bias(m, m.out_channels)}))
            c = m.out_channels
        elif isinstance(m, nn.Linear):
            n_in = h * w * c
            if m.in_features != n_in:
                fail(i, m, f"{m.in_features} inputs, the layer before gives {n_in}")
            if not flat:
                fail(i, m, "a Linear on a spatial input needs a Flatten before it")
            kernel = _np(m.weight).T
            if perm is not None:
                kernel, perm = kernel[perm], None
            layers.append(Layer("dense", (m.out_features, "linear"),
                                {"kernel": kernel, "bias": bias(m, m.out_features)}))
            h, w, c = 1, 1, m.out_features
        elif isinstance(m, nn.ReLU):
            last = layers[-1] if layers else None
            if last is not None and last.kind in ("conv2d", "conv1d", "dense") \
                    and last.args[-1] == "linear":
                last.args = last.args[:-1] + ("relu",)
            else:
                layers.append(Layer("relu"))
        elif isinstance(m, (nn.BatchNorm1d, nn.BatchNorm2d)):
            if m.num_features != c:
                fail(i, m, f"{m.num_features} features, the layer before gives {c}")
            if m.running_mean is None:
                fail(i, m, "needs running statistics (track_running_stats=True)")
            arrays = {"gamma": _np(m.weight) if m.affine else np.ones(c, np.float32),
                      "beta": _np(m.bias) if m.affine else np.zeros(c, np.float32),
                      "moving_mean": _np(m.running_mean),
                      "moving_variance": _np(m.running_var)}
            if perm is not None:
                arrays = {k: v[perm] for k, v in arrays.items()}
            layers.append(Layer("batchnorm", (), arrays, float(m.eps)))
        elif isinstance(m, (nn.MaxPool2d, nn.MaxPool1d)):
            k = _pair(m.kernel_size) if isinstance(m, nn.MaxPool2d) else (1, _pair(m.kernel_size)[0])
            s = _pair(m.stride) if isinstance(m, nn.MaxPool2d) else (1, _pair(m.stride)[0])
            pad = _pair(m.padding)
            if s != k or any(pad) or m.ceil_mode or any(d != 1 for d in _pair(m.dilation)):
                fail(i, m, "cacc pools with stride = window, no padding, dilation or ceil_mode")
            if isinstance(m, nn.MaxPool1d) or (h == 1 and k[0] == 1):
                layers.append(Layer("maxpool1d", (k[1],)))
                w //= k[1]
            elif k[0] == k[1]:
                layers.append(Layer("maxpool2d", (k[0],)))
                h, w = h // k[0], w // k[0]
            else:
                fail(i, m, f"window {k}: cacc pools square windows (or 1 x k on 1 x W)")
        elif isinstance(m, (nn.AdaptiveAvgPool1d, nn.AdaptiveAvgPool2d, nn.AdaptiveMaxPool1d,
                            nn.AdaptiveMaxPool2d)):
            size = m.output_size if isinstance(m.output_size, (tuple, list)) else (m.output_size,)
            if any(s != 1 for s in size):
                fail(i, m, "only a global pool (output size 1) converts")
            avg = isinstance(m, (nn.AdaptiveAvgPool1d, nn.AdaptiveAvgPool2d))
            layers.append(Layer("global_avg_pool" if avg else "global_max_pool"))
            h = w = 1
        elif type(m).__name__ == "GlobalAvgMaxPool":
            layers.append(Layer("global_avg_max_pool"))
            h, w, c = 1, 1, 2 * c
        elif isinstance(m, nn.Flatten):
            if not (h == 1 and w == 1):
                layers.append(Layer("flatten"))
                perm = _flatten_order(h, w, c)
                h, w, c = 1, 1, h * w * c
            flat = True
            continue
        elif isinstance(m, nn.Dropout):
            layers.append(Layer("dropout", (float(m.p),)))
        elif isinstance(m, nn.Softmax):
            if m.dim not in (1, -1):
                fail(i, m, "cacc's softmax is over the features (dim=1)")
            layers.append(Layer("softmax"))
        else:
            fail(i, m, "no cacc layer converts it")
        flat = h == 1 and w == 1
    outputs = h * w * c
    if classes is None:
        classes = (["No Contact", "Contact", "Collision"] if outputs == 3
                   else [f"class{k}" for k in range(outputs)])
    model = Model(cacc_input, layers, list(classes), dict(metadata or {}))
    from .model import check

    check(model, "from_torch")
    return model


def to_torch(model: Model, member: int | None = None):
    """The PyTorch module of a cacc model (eval mode), taking channels-first input: (N, C, H, W),
    or (N, C, W) when the network is 1-D (conv1d / maxpool1d), or (N, K) for a 1 x 1 x K input.
    Its outputs are cacc's, (N, outputs). An ensemble's networks are converted one at a time
    (`member` 0..K-1; cacc's output is their mean): without `member` an ensemble is refused rather
    than quietly converted as its first network."""
    k = 1 + len(model.members)
    if member is None and k > 1:
        raise ModelError(f"an ensemble of {k} networks: to_torch converts one of them "
                         f"(member=0..{k - 1}); cacc's output is their mean")
    if member is not None:
        if not 0 <= member < k:
            raise ModelError(f"member {member}: the model holds networks 0..{k - 1}")
        if member > 0:
            model = Model(model.input_shape, model.members[member - 1], model.classes,
                          model.metadata)
    torch, nn = _torch()
    h, w, c = model.input_shape
    one_d = any(l.kind in ("conv1d", "maxpool1d") for l in model.layers)
    mods = []
    flat_in_torch = h == 1 and w == 1
    perm = None
    t = lambda a: torch.from_numpy(np.ascontiguousarray(a, dtype=np.float32))
    for l in model.layers:
        k = l.kind
        if k in ("conv2d", "conv1d"):
            f, ks, act = l.args
            if k == "conv2d":
                conv = nn.Conv2d(c, f, ks, padding=ks // 2)
                conv.weight.data = t(l.arrays["kernel"].transpose(3, 2, 0, 1))
            else:
                conv = nn.Conv1d(c, f, ks, padding=ks // 2)
                conv.weight.data = t(l.arrays["kernel"].transpose(2, 1, 0))
            conv.bias.data = t(l.arrays["bias"])
            mods.append(conv)
            c = f
        elif k == "dense":
            u, act = l.args
            kernel = l.arrays["kernel"]
            if not flat_in_torch:
                mods.append(nn.Flatten())
                perm = _flatten_order(h, w, c)
            if perm is not None:
                inv = np.empty_like(perm)
                inv[perm] = np.arange(len(perm))
                kernel, perm = kernel[inv], None
            lin = nn.Linear(kernel.shape[0], u)
            lin.weight.data = t(kernel.T)
            lin.bias.data = t(l.arrays["bias"])
            mods.append(lin)
            h, w, c, flat_in_torch = 1, 1, u, True
        elif k == "batchnorm":
            arrays = dict(l.arrays)
            if perm is not None:
                inv = np.empty_like(perm)
                inv[perm] = np.arange(len(perm))
                arrays = {n: v[inv] for n, v in arrays.items()}
            bn = (nn.BatchNorm1d if (flat_in_torch or one_d) else nn.BatchNorm2d)(c, eps=l.epsilon)
            bn.weight.data, bn.bias.data = t(arrays["gamma"]), t(arrays["beta"])
            bn.running_mean.data = t(arrays["moving_mean"])
            bn.running_var.data = t(arrays["moving_variance"])
            mods.append(bn)
        elif k == "relu":
            mods.append(nn.ReLU())
        elif k == "maxpool2d":
            mods.append(nn.MaxPool2d(l.args[0]))
            h, w = h // l.args[0], w // l.args[0]
        elif k == "maxpool1d":
            mods.append(nn.MaxPool1d(l.args[0]))
            w //= l.args[0]
        elif k in ("global_avg_pool", "global_max_pool"):
            avg = k == "global_avg_pool"
            pool = {(True, True): nn.AdaptiveAvgPool1d, (True, False): nn.AdaptiveAvgPool2d,
                    (False, True): nn.AdaptiveMaxPool1d, (False, False): nn.AdaptiveMaxPool2d}
            mods += [pool[(avg, one_d)](1), nn.Flatten()]
            h = w = 1
            flat_in_torch = True
        elif k == "global_avg_max_pool":
            mods.append(GlobalAvgMaxPool())
            h, w, c, flat_in_torch = 1, 1, 2 * c, True
        elif k == "flatten":
            if not flat_in_torch:
                mods.append(nn.Flatten())
                perm = _flatten_order(h, w, c)
            h, w, c, flat_in_torch = 1, 1, h * w * c, True
        elif k == "dropout":
            mods.append(nn.Dropout(l.args[0]))
        elif k == "softmax":
            mods.append(nn.Softmax(dim=1))
        if l.activation == "relu":
            mods.append(nn.ReLU())
    if not flat_in_torch:  # outputs as cacc gives them: channels-last, flattened
        mods += [_ChannelsLastFlatten()()]
    return nn.Sequential(*mods).eval()


def _ChannelsLastFlatten():
    torch, nn = _torch()

    class ChannelsLastFlatten(nn.Module):
        def forward(self, x):
            return (x.permute(0, 2, 3, 1) if x.dim() == 4 else x.permute(0, 2, 1)).flatten(1)

    return ChannelsLastFlatten
