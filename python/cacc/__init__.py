"""cacc in Python: model files, torque logs and tensor files as numpy arrays, and PyTorch models
converted to and from cacc model files. Pure Python on numpy and h5py (PyTorch only for
from_torch / to_torch). The formats are docs/model-format.md, docs/log-format.md and
docs/dataset-format.md."""
from .log import EVENT_DTYPE, Log, LogError, read_log, write_log
from .model import Layer, Model, ModelError, load_model, parse_operating_point, save_model
from .tensors import TensorDataset, TensorError, read_batch, read_dataset, write_batch
from .torch_io import GlobalAvgMaxPool, channels_last, from_torch, to_torch

__version__ = "0.1.0"
__all__ = ["EVENT_DTYPE", "GlobalAvgMaxPool", "Layer", "Log", "LogError", "Model", "ModelError",
           "TensorDataset", "TensorError", "channels_last", "from_torch", "load_model",
           "parse_operating_point", "read_batch", "read_dataset", "read_log", "save_model",
           "to_torch", "write_batch", "write_log"]
