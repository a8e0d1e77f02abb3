#pragma once
/// \file
/// Dense for training: one GEMM over the batch.
#include "cacc/layers/dense.hpp"
#include "cacc/train/layers/common.hpp"

namespace cacc::train {

template <int U, Act A, class T>
struct Trainable<Dense<U, A>, T> {
  DynShape in, out;
  std::size_t n_in;
  Buffer<T> w, b, gw, gb;

  Trainable(DynShape i, DynShape o)
      : in(i), out(o), n_in(i.size()), w(n_in * U), b(U), gw(w.size()), gb(U) {}
  std::vector<Buffer<T>*> params() { return {&w, &b}; }
  std::vector<Buffer<T>*> grads() { return {&gw, &gb}; }

  void forward(const T* x, T* y, const Pass& p) {
    MapR<T> Y(y, p.n, U);
    Y.noalias() = CMapR<T>(x, p.n, Eigen::Index(n_in)) * CMapR<T>(w.data(), Eigen::Index(n_in), U);
    Y.rowwise() += Eigen::Map<const Eigen::Matrix<T, 1, Eigen::Dynamic>>(b.data(), U);
    if constexpr (A == Act::relu) Y = Y.cwiseMax(T(0));
  }
  void backward(const T* x, const T* y, const T* dy, T* dx, const Pass& p) {
    RowMatrix<T> g = CMapR<T>(dy, p.n, U);
    if constexpr (A == Act::relu)
      g = g.cwiseProduct((CMapR<T>(y, p.n, U).array() > T(0)).template cast<T>().matrix());
    MapR<T>(gw.data(), Eigen::Index(n_in), U).noalias() +=
        CMapR<T>(x, p.n, Eigen::Index(n_in)).transpose() * g;
    Eigen::Map<Eigen::Matrix<T, 1, Eigen::Dynamic>>(gb.data(), U) += g.colwise().sum();
    if (dx)
      MapR<T>(dx, p.n, Eigen::Index(n_in)).noalias() =
          g * CMapR<T>(w.data(), Eigen::Index(n_in), U).transpose();
  }
};

} // namespace cacc::train
