"""The package's readers and writers against files cacc's C++ apps wrote and read: a model the
C++ trainer wrote, read and written back, must give cacc-predict the same probabilities; a log
cacc-simulate wrote, read and written back, must give cacc-replay the same detection; a tensor
dataset cacc-dataset wrote must carry the log's labels at its decision points. Needs numpy, h5py."""
import os
import re

from common import SOURCE, TempDirCase, need, predict_raw, run

need("numpy", "h5py")
import unittest  # noqa: E402

import h5py  # noqa: E402
import numpy as np  # noqa: E402

import cacc  # noqa: E402

DEFAULT = os.path.join(SOURCE, "models", "default.h5")


def first_network(m):
    """The model's first network alone (the shipped default is an ensemble)."""
    return cacc.Model(m.input_shape, m.layers, m.classes, dict(m.metadata))


class ModelFiles(TempDirCase):
    def test_a_model_written_back_predicts_the_same(self):
        m = cacc.load_model(DEFAULT)
        self.assertEqual(m.input_shape, (1, 129, 15))
        self.assertEqual(m.classes, ["No Contact", "Contact", "Collision"])
        with h5py.File(DEFAULT) as f:
            self.assertEqual(m.topology, f.attrs["topology"])
            stored = dict(kv.split("=") for kv in str(f.attrs["operating_point"]).split(";"))
            self.assertEqual(len(m.members) + 1, int(f.attrs.get("ensemble", 1)))
        self.assertEqual({k: str(v) for k, v in m.operating_point.items()}, stored)
        cacc.save_model(m, self.path("again.h5"))
        again = cacc.load_model(self.path("again.h5"))
        self.assertEqual(again.metadata, m.metadata)
        self.assertEqual(len(again.members), len(m.members))
        for net, net_again in zip([m.layers] + m.members, [again.layers] + again.members):
            for a, b in zip(net, net_again):
                self.assertEqual(a.piece(), b.piece())
                for k in a.arrays:
                    np.testing.assert_array_equal(a.arrays[k], b.arrays[k])
        x = np.random.default_rng(1).random((6, 1, 129, 15), dtype=np.float32)
        cacc.write_batch(self.path("x.h5"), x)
        p = predict_raw(DEFAULT, self.path("x.h5"), self.dir)
        q = predict_raw(self.path("again.h5"), self.path("x.h5"), self.dir)
        self.assertEqual(p.shape, (6, 3))
        np.testing.assert_array_equal(p, q)
        np.testing.assert_allclose(p.sum(axis=1), 1, atol=1e-5)

    def test_an_ensemble_written_here_predicts_its_members_mean_in_cpp(self):
        import copy
        m = first_network(cacc.load_model(DEFAULT))
        cacc.save_model(m, self.path("first.h5"))
        other = copy.deepcopy(m.layers)
        rng = np.random.default_rng(2)
        for l in other:  # a second network: the same topology, other kernels
            if "kernel" in l.arrays:
                l.arrays["kernel"] = l.arrays["kernel"] * np.float32(0.5) + rng.normal(
                    0, 0.05, l.arrays["kernel"].shape).astype(np.float32)
        second = cacc.Model(m.input_shape, other, m.classes, dict(m.metadata))
        ens = cacc.Model(m.input_shape, m.layers, m.classes, dict(m.metadata), [other])
        cacc.save_model(second, self.path("second.h5"))
        cacc.save_model(ens, self.path("ens.h5"))
        back = cacc.load_model(self.path("ens.h5"))
        self.assertEqual(len(back.members), 1)
        self.assertNotIn("ensemble", back.metadata)
        for a, b in zip(other, back.members[0]):
            for k in a.arrays:
                np.testing.assert_array_equal(a.arrays[k], b.arrays[k])
        x = np.random.default_rng(3).random((5, 1, 129, 15), dtype=np.float32)
        cacc.write_batch(self.path("x.h5"), x)
        p = predict_raw(self.path("first.h5"), self.path("x.h5"), self.dir)
        q = predict_raw(self.path("second.h5"), self.path("x.h5"), self.dir)
        e = predict_raw(self.path("ens.h5"), self.path("x.h5"), self.dir)
        self.assertGreater(np.abs(p - q).max(), 1e-3)  # two different networks
        np.testing.assert_allclose(e, (p + q) / 2, atol=2e-6)
        # PyTorch takes one network of it at a time, never the first one for the whole.
        with self.assertRaisesRegex(cacc.ModelError, "an ensemble of 2 networks: to_torch "
                                    r"converts one of them \(member=0..1\)"):
            cacc.to_torch(back)
        with self.assertRaisesRegex(cacc.ModelError, "member 2: the model holds networks 0..1"):
            cacc.to_torch(back, member=2)
        wrong = cacc.Model(m.input_shape, m.layers, m.classes, {}, [other[:-1]])
        with self.assertRaisesRegex(cacc.ModelError, "member 2 has another topology"):
            cacc.save_model(wrong, self.path("wrong.h5"))

    def test_bad_models_are_refused_naming_the_file(self):
        with self.assertRaisesRegex(cacc.ModelError, "nothing.h5: no such model file"):
            cacc.load_model(self.path("nothing.h5"))
        with open(DEFAULT, "rb") as f:
            head = f.read(2000)
        with open(self.path("cut.h5"), "wb") as f:
            f.write(head)
        with self.assertRaisesRegex(cacc.ModelError, "cut.h5"):
            cacc.load_model(self.path("cut.h5"))
        m = cacc.load_model(DEFAULT)
        m.layers[0].arrays["kernel"][0, 0, 0] = np.nan
        with self.assertRaisesRegex(cacc.ModelError, "layer 0 .conv1d. kernel holds NaN"):
            cacc.save_model(m, self.path("nan.h5"))
        m = cacc.load_model(DEFAULT)
        m.layers[0].arrays["bias"] = np.zeros(31, np.float32)
        with self.assertRaisesRegex(cacc.ModelError, r"bias has shape \(31,\), expected \(32,\)"):
            cacc.save_model(m, self.path("shape.h5"))
        self.assertFalse(os.path.exists(self.path("shape.h5")))
        m = cacc.load_model(DEFAULT)
        m.metadata["operating_point"] = "collision_probability=0.9;confirm=3"
        with self.assertRaisesRegex(cacc.ModelError, "confirm=3"):
            cacc.save_model(m, self.path("op.h5"))
        with self.assertRaisesRegex(cacc.ModelError, "folder"):
            cacc.save_model(cacc.load_model(DEFAULT), self.path("no/such/dir/m.h5"))
        cacc.save_model(cacc.load_model(DEFAULT), self.path("v2.h5"))
        with h5py.File(self.path("v2.h5"), "a") as f:
            f.attrs["version"] = np.int64(2)
        with self.assertRaisesRegex(cacc.ModelError, "v2.h5: model format version 2"):
            cacc.load_model(self.path("v2.h5"))
        with self.assertRaisesRegex(cacc.ModelError, "unknown layer 'conv3d"):
            cacc.model.parse_topology("input(1,2,3);conv3d(4,3,relu)")

    def test_what_the_cpp_loader_refuses_python_refuses_too(self):
        # Each change written past the package's checks (with h5py), then read by both: the C++
        # loader (cacc-predict) and load_model refuse it, naming the file; a save is refused too.
        import subprocess

        from common import BIN

        cacc.write_batch(self.path("x.h5"), np.zeros((1, 1, 129, 15), np.float32))
        bn = next(i for i, l in enumerate(cacc.load_model(DEFAULT).layers) if l.kind == "batchnorm")
        bn_group = f"layers/{bn:02d}_batchnorm"

        def variance(f):
            f[bn_group + "/moving_variance"][0] = -1.0

        def epsilon(f):
            f[bn_group].attrs["epsilon"] = np.float32(-1)

        def meta(key, value):
            return lambda f: f.attrs.__setitem__(key, value)

        cases = [
            ("variance", variance, "moving_variance holds a negative value"),
            ("epsilon", epsilon, "epsilon -1.0 is not above 0"),
            ("lead", meta("window_lead", "abc"), "window_lead 'abc' is not an integer"),
            ("p7", meta("operating_point",
                        "collision_probability=7;confirm_contact=1;confirm_collision=1;hold_ms=0"),
             "collision_probability 7.0 is not in"),
            ("pnan", meta("operating_point",
                          "collision_probability=nan;confirm_contact=1;confirm_collision=1;"
                          "hold_ms=0"), "collision_probability nan is not in"),
            ("ids", meta("joint_ids", "1 2 2 4 5 6 7"), "joint id 2 appears twice"),
            ("span", meta("window_ms", "4"), "a window of 4 ms is not 8 to 128 samples"),
            ("version", meta("version", "one"), "not a model cacc reads"),
        ]
        for name, change, message in cases:
            path = self.path(name + ".h5")
            cacc.save_model(cacc.load_model(DEFAULT), path)
            with h5py.File(path, "a") as f:
                change(f)
            with self.assertRaisesRegex(cacc.ModelError, re.escape(path) + ": .*" + message):
                cacc.load_model(path)
            p = subprocess.run([os.path.join(BIN, "cacc-predict"), "--model", path, "--raw",
                                "--input", self.path("x.h5"), "--output", self.dir],
                               capture_output=True, text=True)
            self.assertNotEqual(p.returncode, 0, name)
            self.assertIn(path, p.stderr, name)
        # A longer window (cacc-train --window-ms 200) and a lead within it load, as in C++.
        path = self.path("long.h5")
        cacc.save_model(cacc.load_model(DEFAULT), path)
        with h5py.File(path, "a") as f:
            f.attrs["window_ms"], f.attrs["window_lead"] = "120", "110"
        self.assertEqual(cacc.load_model(path).metadata["window_lead"], "110")
        m = cacc.load_model(DEFAULT)
        m.layers[0].arrays["kernel"] = m.layers[0].arrays["kernel"].astype(np.float64)
        m.layers[0].arrays["kernel"][0, 0, 0] = 1e39  # infinity as float32
        with self.assertRaisesRegex(cacc.ModelError, "out.h5: layer 0 .conv1d. kernel holds a "
                                    "value beyond float32"):
            cacc.save_model(m, self.path("out.h5"))
        self.assertFalse(os.path.exists(self.path("out.h5")))

    def test_cpp_refuses_what_python_was_told_to_change(self):
        # A model whose topology the compiled networks do not have: the C++ loader must say so.
        m = first_network(cacc.load_model(DEFAULT))
        m.layers.pop(-1)  # no softmax
        cacc.save_model(m, self.path("nosoftmax.h5"))
        cacc.write_batch(self.path("x.h5"), np.zeros((1, 1, 129, 15), np.float32))
        import subprocess

        from common import BIN

        p = subprocess.run([os.path.join(BIN, "cacc-predict"), "--model", self.path("nosoftmax.h5"),
                            "--raw", "--input", self.path("x.h5"), "--output", self.dir],
                           capture_output=True, text=True)
        self.assertNotEqual(p.returncode, 0)
        self.assertIn("nosoftmax.h5", p.stderr)


class Logs(TempDirCase):
    def test_a_simulated_log_written_back_replays_the_same(self):
        run("cacc-simulate", "--seed", 3, "--duration", 8, "--out", self.path("sim.h5"))
        log = cacc.read_log(self.path("sim.h5"))
        self.assertEqual(log.joints, 7)
        self.assertEqual(log.sample_rate_hz, 1000.0)
        np.testing.assert_array_equal(np.diff(log.time_ms), 1)
        # every collision event is labelled Collision over its interval, and only there
        collisions = log.events[log.events["class"] == 2]
        self.assertGreater(len(collisions), 0)
        t0 = log.time_ms[0]
        want = np.zeros(log.samples, bool)
        for e in collisions:
            want[e["start_ms"] - t0:e["end_ms"] - t0] = True
        np.testing.assert_array_equal((log.label & 2) != 0, want)
        cacc.write_log(self.path("again.h5"), log.tau_ext, log.time_ms, log.sample_rate_hz,
                       log.joint_ids, log.joint_names, log.label, log.joint_label, log.q, log.qd,
                       log.events)
        keep = lambda out: [l for l in out.splitlines()
                            if not l.startswith(("log=", "tick_latency", "deadline"))]
        a = keep(run("cacc-replay", "--log", self.path("sim.h5")))
        b = keep(run("cacc-replay", "--log", self.path("again.h5")))
        self.assertIn("collisions=1 found=1 false_alarms=0 minutes=0.482", a)
        self.assertEqual(a, b)

    def test_a_lab_log_is_written_at_its_rate(self):
        tau = np.random.default_rng(2).standard_normal((400, 2))
        log = cacc.write_log(self.path("lab.h5"), tau, sample_rate_hz=500, joint_ids=[3, 5])
        np.testing.assert_array_equal(log.time_ms[:3], [0, 2, 4])
        back = cacc.read_log(self.path("lab.h5"))
        np.testing.assert_array_equal(back.tau_ext, tau)
        self.assertEqual(list(back.joint_ids), [3, 5])
        self.assertEqual(back.sample_rate_hz, 500)

    def test_bad_logs_are_refused(self):
        tau = np.zeros((10, 2))
        with self.assertRaisesRegex(cacc.LogError, "bad.h5: time_ms is not strictly increasing"):
            cacc.write_log(self.path("bad.h5"), tau, time_ms=[0, 1, 2, 2, 3, 4, 5, 6, 7, 8])
        with self.assertRaisesRegex(cacc.LogError, "label holds a class outside 0-3"):
            cacc.write_log(self.path("bad.h5"), tau, label=np.full(10, 4))
        # Values a cast would change are refused, not stored as something else.
        with self.assertRaisesRegex(cacc.LogError, "bad.h5: label holds a class outside 0-3"):
            cacc.write_log(self.path("bad.h5"), tau, label=np.full(10, 256))
        with self.assertRaisesRegex(cacc.LogError, "label holds a value that is not a whole"):
            cacc.write_log(self.path("bad.h5"), tau, label=np.full(10, 1.5))
        with self.assertRaisesRegex(cacc.LogError, "time_ms holds a value that is not a whole"):
            cacc.write_log(self.path("bad.h5"), tau, time_ms=np.arange(10) + 0.5)
        with self.assertRaisesRegex(cacc.LogError, "label holds a class outside 0-3"):
            cacc.write_log(self.path("bad.h5"), tau, label=np.full(10, -1))
        with self.assertRaisesRegex(cacc.LogError, r"label has shape \(9,\)"):
            cacc.write_log(self.path("bad.h5"), tau, label=np.zeros(9))
        with self.assertRaisesRegex(cacc.LogError, "3 joint_ids for 2 columns"):
            cacc.write_log(self.path("bad.h5"), tau, joint_ids=[1, 2, 3])
        self.assertFalse(os.path.exists(self.path("bad.h5")))
        with self.assertRaisesRegex(cacc.LogError, "none.h5: no such log file"):
            cacc.read_log(self.path("none.h5"))


class TensorFiles(TempDirCase):
    def test_a_dataset_carries_the_logs_labels(self):
        run("cacc-simulate", "--seed", 4, "--duration", 8, "--out", self.path("sim.h5"))
        run("cacc-dataset", "--logs", self.path("sim.h5"), "--out", self.path("d.h5"),
            "--representation", "profile", "--stride", 50, "--test-fraction", 0.3, "--seed", 1)
        d = cacc.read_dataset(self.path("d.h5"))
        log = cacc.read_log(self.path("sim.h5"))
        self.assertEqual(d.representation, "profile")
        self.assertEqual(d.x.shape[1:], (1, 129, 2))
        self.assertEqual(set(np.unique(d.split)), {0, 1})
        self.assertEqual(set(np.unique(d.joint)), set(log.joint_ids))
        np.testing.assert_array_equal(d.y, log.label[d.ms - log.time_ms[0]])
        train = d.select("Train")
        self.assertEqual(len(train.x), int(np.sum(d.split == 0)))
        # a batch of it runs through a model of that shape
        cacc.write_batch(self.path("x.h5"), train.x[:4])
        np.testing.assert_array_equal(cacc.read_batch(self.path("x.h5")), train.x[:4])
        with self.assertRaisesRegex(cacc.TensorError, "NaN"):
            cacc.write_batch(self.path("nan.h5"), np.full((1, 3), np.nan))


class Package(TempDirCase):
    def test_the_package_installs_with_pip(self):
        import shutil
        import subprocess
        import sys

        from importlib.util import find_spec

        if find_spec("pip") is None or find_spec("setuptools") is None:
            self.skipTest("pip or setuptools is not installed")
        # a copy: building writes build/ and *.egg-info/ beside the sources
        src = self.path("src")
        shutil.copytree(os.path.join(SOURCE, "python"), src,
                        ignore=shutil.ignore_patterns("__pycache__"))
        p = subprocess.run([sys.executable, "-m", "pip", "install", "--no-build-isolation",
                            "--no-deps", "--no-index", "--target", self.path("site"), src],
                           capture_output=True, text=True)
        self.assertEqual(p.returncode, 0, p.stderr)
        p = subprocess.run([sys.executable, "-c", "import cacc; print(cacc.__file__, "
                            "cacc.load_model(%r).topology)" % DEFAULT],
                           capture_output=True, text=True, cwd=self.dir,
                           env=dict(os.environ, PYTHONPATH=self.path("site")))
        self.assertEqual(p.returncode, 0, p.stderr)
        self.assertIn(self.path("site"), p.stdout)
        self.assertIn("input(1,129,15)", p.stdout)


if __name__ == "__main__":
    unittest.main()
