"""Shared by the Python package's tests: where the cacc build and sources are (CTest passes
CACC_BIN and CACC_SOURCE), a temporary folder per test, running an app."""
import os
import shutil
import subprocess
import sys
import tempfile
import unittest

HERE = os.path.dirname(os.path.abspath(__file__))
SOURCE = os.environ.get("CACC_SOURCE", os.path.normpath(os.path.join(HERE, "..", "..")))
BIN = os.environ.get("CACC_BIN", os.path.join(SOURCE, "build", "bin"))
sys.path.insert(0, os.path.join(SOURCE, "python"))

SKIP = 77  # CTest's SKIP_RETURN_CODE for these tests


def need(*modules):
    """Exits with SKIP, saying which module is missing, when a module cannot be imported."""
    for m in modules:
        try:
            __import__(m)
        except ImportError:
            print(f"skipped: Python module {m} is not installed")
            sys.exit(SKIP)


def run(app, *args):
    """Runs a cacc app; returns its stdout, failing the test with its stderr if it fails."""
    p = subprocess.run([os.path.join(BIN, app), *map(str, args)], capture_output=True, text=True)
    if p.returncode != 0:
        raise AssertionError(f"{app} {' '.join(map(str, args))} failed ({p.returncode}): "
                             f"{p.stderr.strip()}")
    return p.stdout


def predict_raw(model, x_file, work):
    """cacc-predict --raw's probabilities, as an [N, K] float array."""
    import numpy as np

    out = os.path.join(work, "p.csv")
    run("cacc-predict", "--model", model, "--raw", "--input", x_file, "--csv", out,
        "--output", os.path.join(work, "predictions"))
    with open(out) as f:
        rows = [line.rstrip("\n").split(";") for line in f][1:]
    return np.array([[float(v) for v in r[3:]] for r in rows])


class TempDirCase(unittest.TestCase):
    def setUp(self):
        self.dir = tempfile.mkdtemp(prefix="cacc-py-")

    def tearDown(self):
        shutil.rmtree(self.dir, ignore_errors=True)

    def path(self, name):
        return os.path.join(self.dir, name)
