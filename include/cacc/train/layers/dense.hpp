#pragma once
/// \file
/// Dense for training: one GEMM over the batch.
#include "cacc/layers/dense.hpp"
#include "cacc/train/gemm.hpp"
#include "cacc/train/layers/common.hpp"

namespace cacc::train {

template <int U, Act A, class T>
struct Trainable<Dense<U, A>, T> {
  DynShape in, out;
  std::size_t n_in;
  Buffer<T> w, b, gw, gb;
  Buffer<T> g; ///< the gradient at the pre-activation, n x U

  Trainable(DynShape i, DynShape o)
      : in(i), out(o), n_in(i.size()), w(n_in * U), b(U), gw(w.size()), gb(U) {}
  std::vector<Buffer<T>*> params() { return {&w, &b}; }
  std::vector<Buffer<T>*> grads() { return {&gw, &gb}; }

  void forward(const T* x, T* y, const Pass& p) {
    gemm_nn(x, w.data(), y, std::size_t(p.n), n_in, std::size_t(U));
    add_bias_act<A>(y, b.data(), std::size_t(p.n), std::size_t(U));
  }
  void backward(const T* x, const T* y, const T* dy, T* dx, const Pass& p) {
    const std::size_t n = std::size_t(p.n);
    g.resize(n * U);
    act_grad<A>(dy, y, g.data(), n * U);
    gemm_tn_add(x, g.data(), gw.data(), n_in, n, std::size_t(U));
    add_column_sums(g.data(), gb.data(), n, std::size_t(U));
    if (dx) gemm_nt(g.data(), w.data(), dx, n, std::size_t(U), n_in);
  }
};

} // namespace cacc::train
