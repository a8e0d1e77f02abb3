#pragma once
/// \file
/// What every trainable layer sees: the batch, the thread pool, the random source for dropout, and
/// whether this is a training pass. A trainable layer (Trainable<Layer, T>) has
///   Trainable(DynShape in, DynShape out, const Layer-specific params)
///   std::vector<Buffer<T>*> params(), grads()   in the layer's ParamSpec order (Keras layout)
///   void forward(const T* x, T* y, const Pass&)       batch-major H x W x C samples
///   void backward(const T* x, const T* y, const T* dy, T* dx, const Pass&)
///        accumulates parameter gradients (the trainer zeroes them); dx may be null.
#include "cacc/core/aligned.hpp"
#include "cacc/core/random.hpp"
#include "cacc/core/shape.hpp"
#include "cacc/train/thread_pool.hpp"

#include <Eigen/Core>

#include <vector>

namespace cacc::train {

struct Pass {
  int n = 1; ///< samples in the batch
  ThreadPool* pool = nullptr;
  Rng* rng = nullptr;   ///< dropout masks
  bool training = true; ///< false: BatchNorm uses its moving statistics, Dropout is identity
  bool dropout = true;  ///< false: no dropout even in training (gradient checks)
};

template <class T>
using RowMatrix = Eigen::Matrix<T, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
template <class T>
using MapR = Eigen::Map<RowMatrix<T>>;
template <class T>
using CMapR = Eigen::Map<const RowMatrix<T>>;

/// The primary template: a layer with no trainable counterpart fails to compile here.
template <class Layer, class T>
struct Trainable {
  static_assert(sizeof(Layer) == 0, "cacc: this layer has no training implementation");
};

} // namespace cacc::train
