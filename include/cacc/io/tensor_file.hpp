#pragma once
/// \file
/// Batches of preprocessed network inputs (or outputs) in HDF5: dataset /x float32 [N, H, W, C].
#include "cacc/core/error.hpp"
#include "cacc/core/shape.hpp"
#include "cacc/io/atomic.hpp"
#include "cacc/io/hdf5.hpp"

#include <cmath>
#include <string>
#include <vector>

namespace cacc::io {

struct TensorBatch {
  std::size_t n = 0;
  DynShape shape; ///< per sample
  std::vector<float> data;
};

/// Reads `dataset` ([N, H, W, C], or [N, K] for flat samples) and checks it against `expected`
/// (per-sample shape) and for non-finite values.
inline TensorBatch read_tensor_batch(const std::string& path, const std::string& dataset,
                                     DynShape expected) {
  h5::File f = h5::File::open(path);
  auto a = h5::read_array<float>(f.id(), dataset, path);
  TensorBatch b;
  if (a.dims.size() == 4)
    b.shape = DynShape{int(a.dims[1]), int(a.dims[2]), int(a.dims[3])};
  else if (a.dims.size() == 2)
    b.shape = DynShape{1, 1, int(a.dims[1])};
  else
    throw Error(path + ": " + dataset + " has shape " + h5::dims_str(a.dims) +
                ", expected [N, H, W, C]");
  if (!(b.shape == expected))
    throw Error(path + ": " + dataset + " holds samples of " + b.shape.str() +
                ", the network takes " + expected.str());
  b.n = a.dims[0];
  if (b.n == 0) throw Error(path + ": " + dataset + " holds no samples");
  for (std::size_t i = 0; i < a.data.size(); ++i)
    if (!std::isfinite(a.data[i]))
      throw Error(path + ": " + dataset + " sample " + std::to_string(i / expected.size()) +
                  " contains a non-finite value");
  b.data = std::move(a.data);
  return b;
}

inline void write_tensor_batch(const std::string& path, const std::string& dataset,
                               const TensorBatch& b) {
  write_atomically(path, [&](const std::string& tmp) {
    h5::File f = h5::File::create(tmp);
    h5::write_array<float>(
        f.id(), dataset,
        {b.n, std::size_t(b.shape.h), std::size_t(b.shape.w), std::size_t(b.shape.c)},
        b.data.data(), path);
    f.close();
  });
}

} // namespace cacc::io
