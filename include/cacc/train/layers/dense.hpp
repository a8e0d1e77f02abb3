#pragma once
/// \file
/// Dense for training: one GEMM over the batch.
#include "cacc/layers/dense.hpp"
#include "cacc/train/gemm.hpp"
#include "cacc/train/layers/common.hpp"

namespace cacc::train {

/// A dense layer of out.size() units; sizes and activation are run-time values (one
/// instantiation per element type: train/instantiate.hpp).
template <class T>
struct DenseTrain {
  DynShape in, out;
  Act act;
  std::size_t n_in, units;
  Buffer<T> w, b, gw, gb;
  Buffer<T> g; ///< the gradient at the pre-activation, n x units

  DenseTrain(DynShape i, DynShape o, Act a)
      : in(i), out(o), act(a), n_in(i.size()), units(o.size()), w(n_in * units), b(units),
        gw(w.size()), gb(units) {}
  std::vector<Buffer<T>*> params() { return {&w, &b}; }
  std::vector<Buffer<T>*> grads() { return {&gw, &gb}; }

  void forward(const T* x, T* y, const Pass& p);
  void backward(const T* x, const T* y, const T* dy, T* dx, const Pass& p);
};

template <class T>
void DenseTrain<T>::forward(const T* x, T* y, const Pass& p) {
  gemm_nn(x, w.data(), y, std::size_t(p.n), n_in, units);
  add_bias_act(act, y, b.data(), std::size_t(p.n), units);
}

template <class T>
void DenseTrain<T>::backward(const T* x, const T* y, const T* dy, T* dx, const Pass& p) {
  const std::size_t n = std::size_t(p.n);
  g.resize(n * units);
  act_grad(act, dy, y, g.data(), n * units);
  gemm_tn_add(x, g.data(), gw.data(), n_in, n, units);
  add_column_sums(g.data(), gb.data(), n, units);
  if (dx) gemm_nt(g.data(), w.data(), dx, n, units, n_in);
}

template <int U, Act A, class T>
struct Trainable<Dense<U, A>, T> : DenseTrain<T> {
  Trainable(DynShape i, DynShape o) : DenseTrain<T>(i, o, A) {}
};

} // namespace cacc::train

#ifdef CACC_TRAIN_EXTERN
extern template struct cacc::train::DenseTrain<float>;
#endif
