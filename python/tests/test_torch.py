"""PyTorch -> cacc -> PyTorch: networks written the PyTorch way (channels first, nn.Flatten,
nn.Conv1d) converted by cacc.from_torch must give cacc-predict PyTorch's outputs to 1e-4, and
cacc.to_torch of a model file must give the outputs PyTorch computed for the reference fixtures.
Needs numpy, h5py and torch (python3-torch); exits as skipped without them."""
import os

from common import SOURCE, TempDirCase, need, predict_raw

need("numpy", "h5py", "torch")
import unittest  # noqa: E402

import h5py  # noqa: E402
import numpy as np  # noqa: E402
import torch  # noqa: E402
import torch.nn as nn  # noqa: E402

import cacc  # noqa: E402

REFERENCE = os.path.join(SOURCE, "tests", "reference")


def randomise_statistics(net, gen):
    """Trained-looking BatchNorm statistics (fresh ones are the identity)."""
    for m in net.modules():
        if isinstance(m, (nn.BatchNorm1d, nn.BatchNorm2d)):
            with torch.no_grad():
                m.weight.uniform_(0.5, 1.5, generator=gen)
                m.bias.uniform_(-0.5, 0.5, generator=gen)
                m.running_mean.uniform_(-0.5, 0.5, generator=gen)
                m.running_var.uniform_(0.3, 2.0, generator=gen)
    return net.eval()


def thesis_net():
    """The thesis network as one would write it in PyTorch: NCHW, Flatten in (c, h, w) order."""
    layers, cin = [], 3
    for f, k, drop in ((32, 5, None), (32, 3, 0.2), (64, 3, None), (64, 3, 0.3), (128, 3, None),
                       (128, 3, 0.4)):
        layers += [nn.Conv2d(cin, f, k, padding=k // 2), nn.ReLU(), nn.BatchNorm2d(f, eps=1e-3)]
        if drop:
            layers += [nn.MaxPool2d(2), nn.Dropout(drop)]
        cin = f
    layers += [nn.Flatten(), nn.Linear(4 * 4 * 128, 128), nn.ReLU(), nn.BatchNorm1d(128, eps=1e-3),
               nn.Dropout(0.5), nn.Linear(128, 3), nn.Softmax(dim=1)]
    return nn.Sequential(*layers)


def profile_net(channels):
    """ProfileNet's shape in PyTorch's 1-D layers: (N, C, 129) in."""
    return nn.Sequential(
        nn.Conv1d(channels, 16, 5, padding=2), nn.ReLU(), nn.BatchNorm1d(16, eps=1e-3),
        nn.MaxPool1d(2), nn.Conv1d(16, 32, 5, padding="same"), nn.ReLU(),
        nn.BatchNorm1d(32, eps=1e-3), cacc.GlobalAvgMaxPool(), nn.Linear(64, 32), nn.ReLU(),
        nn.Dropout(0.3), nn.Linear(32, 3), nn.Softmax(dim=1))


class FromTorch(TempDirCase):
    def round_trip(self, net, input_shape, n, name):
        gen = torch.Generator().manual_seed(5)
        randomise_statistics(net, gen)
        x = torch.rand((n,) + input_shape, generator=gen)
        with torch.no_grad():
            want = net(x).numpy()
        model = cacc.from_torch(net, input_shape, metadata={"trained_with": "PyTorch"})
        cacc.save_model(model, self.path("m.h5"))
        cacc.write_batch(self.path("x.h5"), cacc.channels_last(x.numpy()))
        got = predict_raw(self.path("m.h5"), self.path("x.h5"), self.dir)
        np.testing.assert_allclose(got, want, atol=1e-4, err_msg=name)
        self.assertGreater(np.abs(want - 1 / 3).max(), 0.05, "outputs that tell nothing apart")
        # and back: the model file as a PyTorch module computes what the original did
        back = cacc.to_torch(cacc.load_model(self.path("m.h5")))
        with torch.no_grad():
            np.testing.assert_allclose(back(x).numpy(), want, atol=1e-5, err_msg=name)
        return model

    def test_thesis_net_runs_in_cacc_as_in_pytorch(self):
        torch.manual_seed(1)
        m = self.round_trip(thesis_net(), (3, 32, 32), 8, "ThesisNet")
        with h5py.File(os.path.join(REFERENCE, "thesis_net.model.h5")) as f:
            self.assertEqual(m.topology, f.attrs["topology"])

    def test_profile_net_runs_in_cacc_as_in_pytorch(self):
        torch.manual_seed(2)
        m = self.round_trip(profile_net(2), (2, 129), 16, "ProfileNet")
        with h5py.File(os.path.join(REFERENCE, "profile_net.model.h5")) as f:
            self.assertEqual(m.topology, f.attrs["topology"])

    def test_what_cacc_cannot_run_is_refused_naming_the_layer(self):
        cases = [
            (nn.Sequential(nn.Conv2d(3, 4, 3, stride=2, padding=1)), (3, 8, 8), "stride 1"),
            (nn.Sequential(nn.Conv2d(3, 4, 4, padding=2)), (3, 8, 8), "odd kernels"),
            (nn.Sequential(nn.Conv2d(3, 4, 3)), (3, 8, 8), "not 'same'"),
            (nn.Sequential(nn.Conv2d(3, 4, 3, padding=1), nn.Linear(256, 3)), (3, 8, 8),
             "layer 1 .Linear.: a Linear on a spatial input needs a Flatten"),
            (nn.Sequential(nn.Flatten(), nn.Linear(100, 3)), (3, 8, 8), "100 inputs"),
            (nn.Sequential(nn.Conv2d(3, 4, 3, padding=1), nn.Tanh()), (3, 8, 8),
             "layer 1 .Tanh.: no cacc layer"),
            (nn.Sequential(nn.MaxPool2d(3, stride=2)), (3, 8, 8), "stride = window"),
        ]
        for net, shape, message in cases:
            with self.assertRaisesRegex(cacc.ModelError, message):
                cacc.from_torch(net, shape)


class Example(TempDirCase):
    def test_the_example_trains_in_pytorch_and_cacc_scores_it_the_same(self):
        import re
        import subprocess
        import sys

        from common import run

        run("cacc-simulate", "--seed", 5, "--duration", 8, "--out", self.path("sim.h5"))
        run("cacc-dataset", "--logs", self.path("sim.h5"), "--out", self.path("d.h5"),
            "--representation", "profile", "--stride", 40, "--test-fraction", 0.3, "--seed", 2)
        env = dict(os.environ, PYTHONPATH=os.path.join(SOURCE, "python"))
        p = subprocess.run([sys.executable, os.path.join(SOURCE, "python", "examples",
                                                         "train_in_pytorch.py"),
                            "--dataset", self.path("d.h5"), "--model", self.path("m.h5"),
                            "--epochs", "2"], capture_output=True, text=True, env=env)
        self.assertEqual(p.returncode, 0, p.stderr)
        torch_acc = float(re.search(r"test accuracy (\d\.\d+)", p.stdout).group(1))
        report = run("cacc-evaluate", "--model", self.path("m.h5"), "--dataset", self.path("d.h5"),
                     "--out", self.path("evaluation"))
        cacc_acc = float(re.search(r"accuracy\s+(\d\.\d+)", report).group(1))
        self.assertAlmostEqual(cacc_acc, torch_acc, places=3)


class ToTorch(unittest.TestCase):
    def test_the_reference_fixtures_compute_pytorchs_outputs(self):
        # Written by tests/reference/make_fixtures.py from PyTorch modules of its own making.
        for name in ("thesis_net", "odd_net", "profile_arm_detrend_net", "layer_global_max",
                     "layer_flatten_dense", "layer_maxpool1d"):
            m = cacc.load_model(os.path.join(REFERENCE, name + ".model.h5"))
            with h5py.File(os.path.join(REFERENCE, name + ".io.h5")) as f:
                x, y = f["x"][()], f["y"][()]
            h, w, c = m.input_shape
            one_d = any(l.kind in ("conv1d", "maxpool1d") for l in m.layers)
            xt = x.transpose(0, 3, 1, 2)  # NHWC -> NCHW
            if one_d:
                xt = xt[:, :, 0, :]
            elif h == 1 and w == 1:
                xt = xt.reshape(len(x), c)
            with torch.no_grad():
                got = cacc.to_torch(m)(torch.from_numpy(np.ascontiguousarray(xt))).numpy()
            np.testing.assert_allclose(got, y.reshape(len(y), -1), atol=1e-5, err_msg=name)
            again = cacc.from_torch(cacc.to_torch(m), xt.shape[1:])
            self.assertEqual(again.topology, m.topology, name)
            for a, b in zip(m.layers, again.layers):
                for k in a.arrays:
                    np.testing.assert_allclose(b.arrays[k], a.arrays[k], atol=0, err_msg=name)


if __name__ == "__main__":
    unittest.main()
