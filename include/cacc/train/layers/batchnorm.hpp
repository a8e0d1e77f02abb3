#pragma once
/// \file
/// BatchNorm for training: batch statistics over N x H x W per channel, moving averages with
/// momentum 0.99 (Keras), moving variance from the unbiased batch variance (as PyTorch; Keras'
/// fused kernel does the same), epsilon 1e-3. At evaluation: the moving statistics.
#include "cacc/layers/batchnorm.hpp"
#include "cacc/train/layers/common.hpp"

#include <cmath>

namespace cacc::train {

template <class T>
struct Trainable<BatchNorm, T> {
  DynShape in, out;
  int c;
  T epsilon = T(1e-3), momentum = T(0.99);
  std::vector<T> gamma, beta, mean, var, ggamma, gbeta, none;
  std::vector<T> xhat, inv_std;

  Trainable(DynShape i, DynShape o)
      : in(i), out(o), c(i.c), gamma(std::size_t(c), T(1)), beta(std::size_t(c), T(0)),
        mean(std::size_t(c), T(0)), var(std::size_t(c), T(1)), ggamma(std::size_t(c)),
        gbeta(std::size_t(c)), inv_std(std::size_t(c)) {}
  std::vector<std::vector<T>*> params() { return {&gamma, &beta, &mean, &var}; }
  /// The moving statistics are not trained: no gradient.
  std::vector<std::vector<T>*> grads() { return {&ggamma, &gbeta, nullptr, nullptr}; }

  void forward(const T* x, T* y, const Pass& p) {
    const std::size_t m = std::size_t(p.n) * in.size() / std::size_t(c);
    if (!p.training) {
      for (std::size_t i = 0; i < m; ++i)
        for (int k = 0; k < c; ++k) {
          const std::size_t j = i * std::size_t(c) + std::size_t(k);
          y[j] = gamma[std::size_t(k)] * (x[j] - mean[std::size_t(k)]) /
                     std::sqrt(var[std::size_t(k)] + epsilon) +
                 beta[std::size_t(k)];
        }
      return;
    }
    std::vector<double> s(std::size_t(c), 0.0), ss(std::size_t(c), 0.0);
    for (std::size_t i = 0; i < m; ++i)
      for (int k = 0; k < c; ++k)
        s[std::size_t(k)] += double(x[i * std::size_t(c) + std::size_t(k)]);
    for (int k = 0; k < c; ++k) s[std::size_t(k)] /= double(m);
    for (std::size_t i = 0; i < m; ++i)
      for (int k = 0; k < c; ++k) {
        const double d = double(x[i * std::size_t(c) + std::size_t(k)]) - s[std::size_t(k)];
        ss[std::size_t(k)] += d * d;
      }
    xhat.resize(m * std::size_t(c));
    for (int k = 0; k < c; ++k) {
      const double v = ss[std::size_t(k)] / double(m);
      inv_std[std::size_t(k)] = T(1.0 / std::sqrt(v + double(epsilon)));
      mean[std::size_t(k)] = T(double(momentum) * double(mean[std::size_t(k)]) +
                               (1 - double(momentum)) * s[std::size_t(k)]);
      const double unbiased = m > 1 ? ss[std::size_t(k)] / double(m - 1) : v;
      var[std::size_t(k)] =
          T(double(momentum) * double(var[std::size_t(k)]) + (1 - double(momentum)) * unbiased);
    }
    for (std::size_t i = 0; i < m; ++i)
      for (int k = 0; k < c; ++k) {
        const std::size_t j = i * std::size_t(c) + std::size_t(k);
        xhat[j] = T((double(x[j]) - s[std::size_t(k)]) * double(inv_std[std::size_t(k)]));
        y[j] = gamma[std::size_t(k)] * xhat[j] + beta[std::size_t(k)];
      }
  }

  void backward(const T*, const T*, const T* dy, T* dx, const Pass& p) {
    const std::size_t m = std::size_t(p.n) * in.size() / std::size_t(c);
    std::vector<double> sg(std::size_t(c), 0.0), sb(std::size_t(c), 0.0);
    for (std::size_t i = 0; i < m; ++i)
      for (int k = 0; k < c; ++k) {
        const std::size_t j = i * std::size_t(c) + std::size_t(k);
        sg[std::size_t(k)] += double(dy[j]) * double(xhat[j]);
        sb[std::size_t(k)] += double(dy[j]);
      }
    for (int k = 0; k < c; ++k)
      ggamma[std::size_t(k)] += T(sg[std::size_t(k)]),
          gbeta[std::size_t(k)] += T(sb[std::size_t(k)]);
    if (!dx) return;
    for (std::size_t i = 0; i < m; ++i)
      for (int k = 0; k < c; ++k) {
        const std::size_t j = i * std::size_t(c) + std::size_t(k);
        const double g =
            double(gamma[std::size_t(k)]) * double(inv_std[std::size_t(k)]) / double(m);
        dx[j] = T(g * (double(m) * double(dy[j]) - sb[std::size_t(k)] -
                       double(xhat[j]) * sg[std::size_t(k)]));
      }
  }
};

} // namespace cacc::train
