"""The two file rules every reader and writer of the package follows: a file that cannot be
opened is refused in one line naming it (as the C++ apps do), and an output appears whole or not
at all (written next to the target, then renamed)."""
from __future__ import annotations

import contextlib
import os
import tempfile

import h5py


def open_h5(path: str, error, what: str = "file") -> h5py.File:
    """`path` opened for reading; `error` (an exception class) naming it when that fails."""
    if not os.path.isfile(path):
        raise error(f"{path}: no such {what}")
    try:
        return h5py.File(path, "r")
    except OSError as e:
        raise error(f"{path}: not a readable HDF5 file ({e})") from None


@contextlib.contextmanager
def staged_h5(path: str, error):
    """Yields an HDF5 file open for writing next to `path`, renamed onto it when the block ends
    without an exception; removed otherwise."""
    folder = os.path.dirname(os.path.abspath(path))
    if not os.path.isdir(folder):
        raise error(f"{path}: the folder {folder} does not exist")
    fd, tmp = tempfile.mkstemp(prefix=".cacc-", suffix=".h5", dir=folder)
    os.close(fd)
    try:
        with h5py.File(tmp, "w") as f:
            yield f
        os.replace(tmp, path)
    finally:
        if os.path.exists(tmp):
            os.remove(tmp)
