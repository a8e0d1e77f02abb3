#pragma once
/// \file
/// What every trainable layer sees: the batch, the thread pool, the random source for dropout, and
/// whether this is a training pass. A trainable layer (Trainable<Layer, T>) has
///   Trainable(DynShape in, DynShape out, const Layer-specific params)
///   std::vector<Buffer<T>*> params(), grads()   in the layer's ParamSpec order (Keras layout)
///   void forward(const T* x, T* y, const Pass&)       batch-major H x W x C samples
///   void backward(const T* x, const T* y, const T* dy, T* dx, const Pass&)
///        accumulates parameter gradients (the trainer zeroes them); dx may be null.
#include "cacc/core/activation.hpp"
#include "cacc/core/aligned.hpp"
#include "cacc/core/random.hpp"
#include "cacc/core/shape.hpp"
#include "cacc/train/thread_pool.hpp"

#include <cstddef>
#include <vector>

namespace cacc::train {

struct Pass {
  int n = 1; ///< samples in the batch
  ThreadPool* pool = nullptr;
  Rng* rng = nullptr;   ///< dropout masks
  bool training = true; ///< false: BatchNorm uses its moving statistics, Dropout is identity
  bool dropout = true;  ///< false: no dropout even in training (gradient checks)
};

/// y (rows x cols, row-major) += the bias of each column, then the activation.
template <Act A, class T>
void add_bias_act(T* y, const T* bias, std::size_t rows, std::size_t cols) {
  for (std::size_t r = 0; r < rows; ++r) {
    T* row = y + r * cols;
    for (std::size_t j = 0; j < cols; ++j) {
      const T v = row[j] + bias[j];
      row[j] = A == Act::relu && v < T(0) ? T(0) : v;
    }
  }
}

/// g = dy through the activation whose output was y (n values).
template <Act A, class T>
void act_grad(const T* dy, const T* y, T* g, std::size_t n) {
  for (std::size_t i = 0; i < n; ++i) g[i] = A == Act::relu && !(y[i] > T(0)) ? T(0) : dy[i];
}

/// sums[j] += the sum of column j of g (rows x cols, row-major).
template <class T>
void add_column_sums(const T* g, T* sums, std::size_t rows, std::size_t cols) {
  for (std::size_t r = 0; r < rows; ++r)
    for (std::size_t j = 0; j < cols; ++j) sums[j] += g[r * cols + j];
}

/// The same with the activation a run-time value (one instantiation serves every layer).
template <class T>
void add_bias_act(Act a, T* y, const T* bias, std::size_t rows, std::size_t cols) {
  if (a == Act::relu)
    add_bias_act<Act::relu>(y, bias, rows, cols);
  else
    add_bias_act<Act::linear>(y, bias, rows, cols);
}
template <class T>
void act_grad(Act a, const T* dy, const T* y, T* g, std::size_t n) {
  if (a == Act::relu)
    act_grad<Act::relu>(dy, y, g, n);
  else
    act_grad<Act::linear>(dy, y, g, n);
}

/// The primary template: a layer with no trainable counterpart fails to compile here.
template <class Layer, class T>
struct Trainable {
  static_assert(sizeof(Layer) == 0, "cacc: this layer has no training implementation");
};

} // namespace cacc::train
