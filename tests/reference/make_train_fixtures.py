#!/usr/bin/env python3
"""Reference data for the training engine, from Debian's python3-torch:

  train_thesis_net.model.h5  start weights (model format); train_profile_net.* the same for
                             ProfileNet (a batch /x [N,1,129,2])
  train_thesis_net.grad.h5   (computed in float64) a batch /x [N,32,32,3], /y [N], /class_weight [3]; the loss
                             (Keras semantics: mean over the batch of class-weighted cross-entropy,
                             BatchNorm in training mode with batch statistics, no dropout) as /loss;
                             every parameter's gradient in Keras layout as /grad/NN_kind/<name>;
                             the BatchNorm running statistics after the step (momentum 0.99) as
                             /running/NN_batchnorm/{moving_mean,moving_variance}
  optimiser_steps.h5         /p0, /g1, /g2 (two gradients); the parameters after two steps of
                             SGD with momentum 0.9 (and Nesterov), RMSprop (rho 0.9, eps 1e-7) and
                             Adam (PyTorch's formulation) as /sgd, /nesterov, /rmsprop, /adam_torch

Usage: /usr/bin/python3 tests/reference/make_train_fixtures.py
"""
import os
import sys

import h5py
import numpy as np
import torch

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
from make_fixtures import build, profile_family, thesis_family, write_model  # noqa: E402


def keras_grad(kind, name, g):
    if kind == "conv2d" and name == "kernel":
        return g.permute(2, 3, 1, 0)
    if kind == "conv1d" and name == "kernel":
        return g[:, :, 0, :].permute(2, 1, 0)
    if kind == "dense" and name == "kernel":
        return g.t()
    return g


def thesis_gradients():
    net_gradients("thesis_net", thesis_family(32, 64, 128, 128, 3), 5, 11)


def net_gradients(name, family, torch_seed, gen_seed):
    torch.manual_seed(torch_seed)
    gen = torch.Generator().manual_seed(gen_seed)
    input_shape, layers = family
    net, params, _ = build(input_shape, layers, gen)
    write_model(os.path.join(HERE, f"train_{name}.model.h5"), input_shape, layers, params,
                ["No Contact", "Contact", "Collision"])
    net = net.double().train()  # float64: a reference whose own rounding is negligible
    for m in net.modules():
        if isinstance(m, torch.nn.Dropout):
            m.p = 0.0  # masks are the engine's own (tested apart); here dropout is off
        if isinstance(m, (torch.nn.BatchNorm1d, torch.nn.BatchNorm2d)):
            m.momentum = 0.01  # PyTorch's momentum is 1 - Keras' 0.99
    n = 8
    x = torch.rand((n,) + tuple(input_shape), generator=gen).double()
    y = torch.tensor([0, 1, 2, 2, 0, 1, 2, 0])
    w = torch.tensor([1.0, 1.5, 3.0], dtype=torch.float64)
    probs = net(x)
    loss = (-torch.log(probs[torch.arange(n), y]) * w[y]).mean()  # Keras: divide by N
    loss.backward()
    with h5py.File(os.path.join(HERE, f"train_{name}.grad.h5"), "w") as f:
        f["x"] = x.numpy()
        f["y"] = y.numpy().astype(np.uint8)
        f["class_weight"] = w.numpy()
        f["loss"] = np.float64(loss.item())
        # Walk the module list in the same order as the layer list.
        mods = [m for m in net if not isinstance(m, torch.nn.ReLU) or True]
        li = 0
        mi = 1  # skip ToNCHW
        for i, layer in enumerate(layers):
            kind = layer[0]
            mod = mods[mi]
            if kind in ("conv2d", "conv1d", "dense"):
                g = f.create_group(f"grad/{i:02d}_{kind}")
                g["kernel"] = keras_grad(kind, "kernel", mod.weight.grad).numpy()
                g["bias"] = mod.bias.grad.numpy()
                mi += 2 if layer[-1] == "relu" else 1
            elif kind == "batchnorm":
                g = f.create_group(f"grad/{i:02d}_{kind}")
                g["gamma"] = mod.weight.grad.numpy()
                g["beta"] = mod.bias.grad.numpy()
                r = f.create_group(f"running/{i:02d}_{kind}")
                r["moving_mean"] = mod.running_mean.numpy()
                r["moving_variance"] = mod.running_var.numpy()
                mi += 1
            else:
                mi += 1
            li += 1
        f.attrs["note"] = "BatchNorm running variance is PyTorch's (unbiased batch variance)"


def optimiser_steps():
    rng = np.random.default_rng(3)
    p0 = rng.standard_normal(50).astype(np.float32)
    g1 = rng.standard_normal(50).astype(np.float32) * 0.1
    g2 = rng.standard_normal(50).astype(np.float32) * 0.1
    out = {}
    for name, make in {
        "sgd": lambda p: torch.optim.SGD([p], lr=0.01, momentum=0.9),
        "nesterov": lambda p: torch.optim.SGD([p], lr=0.01, momentum=0.9, nesterov=True),
        "rmsprop": lambda p: torch.optim.RMSprop([p], lr=0.001, alpha=0.9, eps=1e-7),
        "adam_torch": lambda p: torch.optim.Adam([p], lr=0.001, betas=(0.9, 0.999), eps=1e-7),
        "adamw_torch": lambda p: torch.optim.AdamW(
            [p], lr=0.001, betas=(0.9, 0.999), eps=1e-7, weight_decay=0.05),
    }.items():
        p = torch.nn.Parameter(torch.tensor(p0))
        opt = make(p)
        for g in (g1, g2):
            p.grad = torch.tensor(g)
            opt.step()
        out[name] = p.detach().numpy()
    with h5py.File(os.path.join(HERE, "optimiser_steps.h5"), "w") as f:
        f["p0"], f["g1"], f["g2"] = p0, g1, g2
        for k, v in out.items():
            f[k] = v


if __name__ == "__main__":
    thesis_gradients()
    net_gradients("profile_net", profile_family(129, 2, 16, 32, 32, 3), 6, 12)
    optimiser_steps()
    print("wrote train fixtures")
