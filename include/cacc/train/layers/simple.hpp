#pragma once
/// \file
/// ReLU, MaxPool2D/1D, global pooling, Dropout (inverted, seeded mask), Flatten, Softmax for
/// training.
#include "cacc/layers/dropout.hpp"
#include "cacc/layers/flatten.hpp"
#include "cacc/layers/global_pool.hpp"
#include "cacc/layers/maxpool2d.hpp"
#include "cacc/layers/relu.hpp"
#include "cacc/layers/softmax.hpp"
#include "cacc/train/layers/common.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>

namespace cacc::train {

/// Layers without trainable parameters.
template <class T>
struct NoParams {
  std::vector<Buffer<T>*> params() { return {}; }
  std::vector<Buffer<T>*> grads() { return {}; }
};

/// f(s) for every sample of the batch, samples split over the pool.
template <class F>
void parallel_samples(const Pass& p, F&& f) {
  p.pool->for_ranges(std::size_t(p.n), [&](int, std::size_t lo, std::size_t hi) {
    for (std::size_t s = lo; s < hi; ++s) f(int(s));
  });
}
/// f(i) for every element of the batch (per_sample elements a sample).
template <class F>
void parallel_elements(const Pass& p, std::size_t per_sample, F&& f) {
  p.pool->for_ranges(std::size_t(p.n), [&](int, std::size_t lo, std::size_t hi) {
    for (std::size_t i = lo * per_sample; i < hi * per_sample; ++i) f(i);
  });
}

template <class T>
struct Trainable<ReLU, T> : NoParams<T> {
  DynShape in, out;
  Trainable(DynShape i, DynShape o) : in(i), out(o) {}
  void forward(const T* x, T* y, const Pass& p) {
    for (std::size_t i = 0; i < std::size_t(p.n) * in.size(); ++i) y[i] = std::max(x[i], T(0));
  }
  void backward(const T*, const T* y, const T* dy, T* dx, const Pass& p) {
    if (dx)
      for (std::size_t i = 0; i < std::size_t(p.n) * in.size(); ++i)
        dx[i] = y[i] > T(0) ? dy[i] : T(0);
  }
};

/// PH x PW windows, stride (PH, PW).
template <int PH, int PW, class T>
struct TrainableMaxPool : NoParams<T> {
  DynShape in, out;
  std::vector<std::uint32_t> arg; // input index of each output's maximum
  TrainableMaxPool(DynShape i, DynShape o) : in(i), out(o) {}
  void forward(const T* x, T* y, const Pass& p) {
    arg.resize(std::size_t(p.n) * out.size());
    parallel_samples(p, [&](int s) { forward_one(x, y, s); });
  }
  void forward_one(const T* x, T* y, int s) {
    for (int oy = 0; oy < out.h; ++oy)
      for (int ox = 0; ox < out.w; ++ox)
        for (int c = 0; c < out.c; ++c) {
          std::size_t best =
              (std::size_t(oy * PH) * in.w + std::size_t(ox * PW)) * in.c + std::size_t(c);
          for (int dy = 0; dy < PH; ++dy)
            for (int dx = 0; dx < PW; ++dx) {
              const std::size_t i =
                  (std::size_t(oy * PH + dy) * in.w + std::size_t(ox * PW + dx)) * in.c +
                  std::size_t(c);
              if (x[std::size_t(s) * in.size() + i] > x[std::size_t(s) * in.size() + best])
                best = i;
            }
          const std::size_t o = std::size_t(s) * out.size() +
                                (std::size_t(oy) * out.w + std::size_t(ox)) * out.c +
                                std::size_t(c);
          y[o] = x[std::size_t(s) * in.size() + best];
          arg[o] = std::uint32_t(best);
        }
  }
  void backward(const T*, const T*, const T* dy, T* dx, const Pass& p) {
    if (!dx) return;
    std::fill_n(dx, std::size_t(p.n) * in.size(), T(0));
    for (int s = 0; s < p.n; ++s)
      for (std::size_t o = 0; o < out.size(); ++o)
        dx[std::size_t(s) * in.size() + arg[std::size_t(s) * out.size() + o]] +=
            dy[std::size_t(s) * out.size() + o];
  }
};

template <int P, class T>
struct Trainable<MaxPool2D<P>, T> : TrainableMaxPool<P, P, T> {
  using TrainableMaxPool<P, P, T>::TrainableMaxPool;
};
template <int P, class T>
struct Trainable<MaxPool1D<P>, T> : TrainableMaxPool<1, P, T> {
  using TrainableMaxPool<1, P, T>::TrainableMaxPool;
};

/// Means and / or maxima of each channel over all pixels; the gradient of a maximum goes to the
/// first pixel that holds it (as PyTorch's max).
template <bool Avg, bool Max, class T>
struct TrainableGlobalPool : NoParams<T> {
  DynShape in, out;
  std::vector<std::uint32_t> arg; // pixel of each sample's and channel's maximum
  TrainableGlobalPool(DynShape i, DynShape o) : in(i), out(o) {}
  void forward(const T* x, T* y, const Pass& p) {
    const std::size_t hw = std::size_t(in.h) * in.w, c = std::size_t(in.c);
    arg.resize(std::size_t(p.n) * c);
    parallel_samples(p, [&](int s) {
      const T* xs = x + std::size_t(s) * in.size();
      T* ys = y + std::size_t(s) * out.size();
      for (std::size_t ch = 0; ch < c; ++ch) {
        T sum = 0, best = xs[ch];
        std::uint32_t at = 0;
        for (std::size_t i = 0; i < hw; ++i) {
          const T v = xs[i * c + ch];
          sum += v;
          if (v > best) best = v, at = std::uint32_t(i);
        }
        if constexpr (Avg) ys[ch] = sum / T(hw);
        if constexpr (Max) ys[(Avg ? c : 0) + ch] = best, arg[std::size_t(s) * c + ch] = at;
      }
    });
  }
  void backward(const T*, const T*, const T* dy, T* dx, const Pass& p) {
    if (!dx) return;
    const std::size_t hw = std::size_t(in.h) * in.w, c = std::size_t(in.c);
    parallel_samples(p, [&](int s) {
      T* d = dx + std::size_t(s) * in.size();
      const T* g = dy + std::size_t(s) * out.size();
      for (std::size_t i = 0; i < hw; ++i)
        for (std::size_t ch = 0; ch < c; ++ch) d[i * c + ch] = Avg ? g[ch] / T(hw) : T(0);
      if constexpr (Max)
        for (std::size_t ch = 0; ch < c; ++ch)
          d[std::size_t(arg[std::size_t(s) * c + ch]) * c + ch] += g[(Avg ? c : 0) + ch];
    });
  }
};
template <class T>
struct Trainable<GlobalAveragePool, T> : TrainableGlobalPool<true, false, T> {
  using TrainableGlobalPool<true, false, T>::TrainableGlobalPool;
};
template <class T>
struct Trainable<GlobalMaxPool, T> : TrainableGlobalPool<false, true, T> {
  using TrainableGlobalPool<false, true, T>::TrainableGlobalPool;
};
template <class T>
struct Trainable<GlobalAvgMaxPool, T> : TrainableGlobalPool<true, true, T> {
  using TrainableGlobalPool<true, true, T>::TrainableGlobalPool;
};

template <float R, class T>
struct Trainable<Dropout<R>, T> : NoParams<T> {
  DynShape in, out;
  Buffer<T> mask;
  bool active = false;
  /// The rate used in training: the layer's own unless Trainer::set_dropout overrides it (a
  /// run-time hyper-parameter: inference ignores dropout, so the topology stays the same).
  static constexpr double own_rate = double(R);
  double rate = own_rate;
  Trainable(DynShape i, DynShape o) : in(i), out(o) {}
  void forward(const T* x, T* y, const Pass& p) {
    const std::size_t n = std::size_t(p.n) * in.size();
    active = p.training && p.dropout && rate > 0.0;
    if (!active) {
      parallel_elements(p, in.size(), [&](std::size_t i) { y[i] = x[i]; });
      return;
    }
    mask.resize(n);
    const T keep = T(1) / T(1 - rate);
    for (std::size_t i = 0; i < n; ++i)
      y[i] = x[i] * (mask[i] = p.rng->uniform() >= rate ? keep : T(0));
  }
  void backward(const T*, const T*, const T* dy, T* dx, const Pass& p) {
    if (!dx) return;
    const std::size_t n = std::size_t(p.n) * in.size();
    for (std::size_t i = 0; i < n; ++i) dx[i] = active ? dy[i] * mask[i] : dy[i];
  }
};

template <class T>
struct Trainable<Flatten, T> : NoParams<T> {
  DynShape in, out;
  Trainable(DynShape i, DynShape o) : in(i), out(o) {}
  void forward(const T* x, T* y, const Pass& p) { std::copy_n(x, std::size_t(p.n) * in.size(), y); }
  void backward(const T*, const T*, const T* dy, T* dx, const Pass& p) {
    if (dx) std::copy_n(dy, std::size_t(p.n) * in.size(), dx);
  }
};

template <class T>
struct Trainable<Softmax, T> : NoParams<T> {
  DynShape in, out;
  Trainable(DynShape i, DynShape o) : in(i), out(o) {}
  void forward(const T* x, T* y, const Pass& p) {
    const int k = in.c;
    for (int s = 0; s < p.n; ++s) {
      const T* a = x + std::size_t(s) * std::size_t(k);
      T* b = y + std::size_t(s) * std::size_t(k);
      const T m = *std::max_element(a, a + k);
      T sum = 0;
      for (int c = 0; c < k; ++c) sum += (b[c] = std::exp(a[c] - m));
      for (int c = 0; c < k; ++c) b[c] /= sum;
    }
  }
  void backward(const T*, const T* y, const T* dy, T* dx, const Pass& p) {
    if (!dx) return;
    const int k = in.c;
    for (int s = 0; s < p.n; ++s) {
      const T* yy = y + std::size_t(s) * std::size_t(k);
      const T* g = dy + std::size_t(s) * std::size_t(k);
      T dot = 0;
      for (int c = 0; c < k; ++c) dot += g[c] * yy[c];
      for (int c = 0; c < k; ++c)
        dx[std::size_t(s) * std::size_t(k) + std::size_t(c)] = yy[c] * (g[c] - dot);
    }
  }
};

} // namespace cacc::train
