#pragma once
/// \file
/// BatchNorm for training: batch statistics over N x H x W per channel, moving averages with
/// momentum 0.99 (Keras), moving variance from the unbiased batch variance (as PyTorch; Keras'
/// fused kernel does the same), epsilon 1e-3. At evaluation: the moving statistics.
/// Precise BatchNorm (Wu & Johnson 2021, "Rethinking Batch in BatchNorm"; PyTorch's
/// `torch.optim.swa_utils.update_bn`): with `averaged` >= 0 a training pass makes the moving
/// statistics the plain average of the batch statistics of every pass since it was set to 0
/// (the mean of the batch means, the mean of the unbiased batch variances) instead of a
/// momentum average.
#include "cacc/layers/batchnorm.hpp"
#include "cacc/train/layers/common.hpp"

#include <cmath>

namespace cacc::train {

template <class T>
struct Trainable<BatchNorm, T> {
  DynShape in, out;
  int c;
  T epsilon = T(1e-3), momentum = T(0.99);
  long averaged = -1; ///< >= 0: batches averaged so far (precise BatchNorm); -1: momentum
  Buffer<T> gamma, beta, mean, var, ggamma, gbeta, none;
  Buffer<T> xhat, inv_std;

  Trainable(DynShape i, DynShape o)
      : in(i), out(o), c(i.c), gamma(std::size_t(c), T(1)), beta(std::size_t(c), T(0)),
        mean(std::size_t(c), T(0)), var(std::size_t(c), T(1)), ggamma(std::size_t(c)),
        gbeta(std::size_t(c)), inv_std(std::size_t(c)) {}
  std::vector<Buffer<T>*> params() { return {&gamma, &beta, &mean, &var}; }
  /// The moving statistics are not trained: no gradient.
  std::vector<Buffer<T>*> grads() { return {&ggamma, &gbeta, nullptr, nullptr}; }

  /// Per-channel sums over samples [lo, hi) of f(sample element index j, channel k).
  template <class F>
  std::vector<double> channel_sums(const Pass& p, F&& f) const {
    const std::size_t per = in.size() / std::size_t(c); // pixels per sample
    const int chunks = std::min(p.pool->threads(), std::max(p.n, 1));
    std::vector<std::vector<double>> part(std::size_t(chunks),
                                          std::vector<double>(std::size_t(c), 0.0));
    p.pool->for_ranges(std::size_t(p.n), [&](int ch, std::size_t lo, std::size_t hi) {
      auto& acc = part[std::size_t(ch)];
      for (std::size_t i = lo * per; i < hi * per; ++i)
        for (int k = 0; k < c; ++k)
          acc[std::size_t(k)] += f(i * std::size_t(c) + std::size_t(k), k);
    });
    std::vector<double> sum(std::size_t(c), 0.0);
    for (const auto& a : part) // in chunk order: the same sums for a thread count
      for (int k = 0; k < c; ++k) sum[std::size_t(k)] += a[std::size_t(k)];
    return sum;
  }
  template <class F>
  void each_element(const Pass& p, F&& f) const {
    const std::size_t per = in.size();
    p.pool->for_ranges(std::size_t(p.n), [&](int, std::size_t lo, std::size_t hi) {
      for (std::size_t i = lo * per / std::size_t(c); i < hi * per / std::size_t(c); ++i)
        for (int k = 0; k < c; ++k) f(i * std::size_t(c) + std::size_t(k), std::size_t(k));
    });
  }

  void forward(const T* x, T* y, const Pass& p);
  void backward(const T* x, const T* y, const T* dy, T* dx, const Pass& p);
};

template <class T>
void Trainable<BatchNorm, T>::forward(const T* x, T* y, const Pass& p) {
  const std::size_t m = std::size_t(p.n) * in.size() / std::size_t(c);
  if (!p.training) {
    Buffer<T> scale(static_cast<std::size_t>(c)), shift(static_cast<std::size_t>(c));
    for (int k = 0; k < c; ++k) {
      scale[std::size_t(k)] = gamma[std::size_t(k)] / std::sqrt(var[std::size_t(k)] + epsilon);
      shift[std::size_t(k)] = beta[std::size_t(k)] - mean[std::size_t(k)] * scale[std::size_t(k)];
    }
    each_element(p, [&](std::size_t j, std::size_t k) { y[j] = x[j] * scale[k] + shift[k]; });
    return;
  }
  std::vector<double> mu = channel_sums(p, [&](std::size_t j, int) { return double(x[j]); });
  for (auto& v : mu) v /= double(m);
  const std::vector<double> ss = channel_sums(p, [&](std::size_t j, int k) {
    const double d = double(x[j]) - mu[std::size_t(k)];
    return d * d;
  });
  xhat.resize(m * std::size_t(c));
  const double mom = averaged >= 0 ? double(averaged) / double(averaged + 1) : double(momentum);
  if (averaged >= 0) ++averaged;
  for (int k = 0; k < c; ++k) {
    const double v = ss[std::size_t(k)] / double(m);
    inv_std[std::size_t(k)] = T(1.0 / std::sqrt(v + double(epsilon)));
    mean[std::size_t(k)] = T(mom * double(mean[std::size_t(k)]) + (1 - mom) * mu[std::size_t(k)]);
    const double unbiased = m > 1 ? ss[std::size_t(k)] / double(m - 1) : v;
    var[std::size_t(k)] = T(mom * double(var[std::size_t(k)]) + (1 - mom) * unbiased);
  }
  each_element(p, [&](std::size_t j, std::size_t k) {
    xhat[j] = T((double(x[j]) - mu[k]) * double(inv_std[k]));
    y[j] = gamma[k] * xhat[j] + beta[k];
  });
}

template <class T>
void Trainable<BatchNorm, T>::backward(const T*, const T*, const T* dy, T* dx, const Pass& p) {
  const std::size_t m = std::size_t(p.n) * in.size() / std::size_t(c);
  const std::vector<double> sg =
      channel_sums(p, [&](std::size_t j, int) { return double(dy[j]) * double(xhat[j]); });
  const std::vector<double> sb = channel_sums(p, [&](std::size_t j, int) { return double(dy[j]); });
  for (int k = 0; k < c; ++k)
    ggamma[std::size_t(k)] += T(sg[std::size_t(k)]), gbeta[std::size_t(k)] += T(sb[std::size_t(k)]);
  if (!dx) return;
  each_element(p, [&](std::size_t j, std::size_t k) {
    const double g = double(gamma[k]) * double(inv_std[k]) / double(m);
    dx[j] = T(g * (double(m) * double(dy[j]) - sb[k] - double(xhat[j]) * sg[k]));
  });
}

} // namespace cacc::train

#ifdef CACC_TRAIN_EXTERN
extern template struct cacc::train::Trainable<cacc::BatchNorm, float>;
#endif
