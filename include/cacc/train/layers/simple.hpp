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

/// ph x pw windows, stride (ph, pw); the window a run-time value (train/instantiate.hpp).
template <class T>
struct MaxPoolTrain : NoParams<T> {
  DynShape in, out;
  int ph, pw;
  std::vector<std::uint32_t> arg; // input index of each output's maximum
  MaxPoolTrain(DynShape i, DynShape o, int pool_h, int pool_w)
      : in(i), out(o), ph(pool_h), pw(pool_w) {}
  void forward(const T* x, T* y, const Pass& p);
  void forward_one(const T* x, T* y, int s);
  void backward(const T* x, const T* y, const T* dy, T* dx, const Pass& p);
};

template <class T>
void MaxPoolTrain<T>::forward(const T* x, T* y, const Pass& p) {
  arg.resize(std::size_t(p.n) * out.size());
  parallel_samples(p, [&](int s) { forward_one(x, y, s); });
}

template <class T>
void MaxPoolTrain<T>::forward_one(const T* x, T* y, int s) {
  const T* xs = x + std::size_t(s) * in.size();
  for (int oy = 0; oy < out.h; ++oy)
    for (int ox = 0; ox < out.w; ++ox)
      for (int c = 0; c < out.c; ++c) {
        std::size_t best =
            (std::size_t(oy * ph) * std::size_t(in.w) + std::size_t(ox * pw)) * std::size_t(in.c) +
            std::size_t(c);
        for (int dy = 0; dy < ph; ++dy)
          for (int dx = 0; dx < pw; ++dx) {
            const std::size_t i =
                (std::size_t(oy * ph + dy) * std::size_t(in.w) + std::size_t(ox * pw + dx)) *
                    std::size_t(in.c) +
                std::size_t(c);
            if (xs[i] > xs[best]) best = i;
          }
        const std::size_t o =
            std::size_t(s) * out.size() +
            (std::size_t(oy) * std::size_t(out.w) + std::size_t(ox)) * std::size_t(out.c) +
            std::size_t(c);
        y[o] = xs[best];
        arg[o] = std::uint32_t(best);
      }
}

template <class T>
void MaxPoolTrain<T>::backward(const T*, const T*, const T* dy, T* dx, const Pass& p) {
  if (!dx) return;
  std::fill_n(dx, std::size_t(p.n) * in.size(), T(0));
  for (int s = 0; s < p.n; ++s)
    for (std::size_t o = 0; o < out.size(); ++o)
      dx[std::size_t(s) * in.size() + arg[std::size_t(s) * out.size() + o]] +=
          dy[std::size_t(s) * out.size() + o];
}

template <int P, class T>
struct Trainable<MaxPool2D<P>, T> : MaxPoolTrain<T> {
  Trainable(DynShape i, DynShape o) : MaxPoolTrain<T>(i, o, P, P) {}
};
template <int P, class T>
struct Trainable<MaxPool1D<P>, T> : MaxPoolTrain<T> {
  Trainable(DynShape i, DynShape o) : MaxPoolTrain<T>(i, o, 1, P) {}
};

/// Means and / or maxima of each channel over all pixels; the gradient of a maximum goes to the
/// first pixel that holds it (as PyTorch's max).
template <class T>
struct GlobalPoolTrain : NoParams<T> {
  DynShape in, out;
  bool avg, max;
  std::vector<std::uint32_t> arg; // pixel of each sample's and channel's maximum
  GlobalPoolTrain(DynShape i, DynShape o, bool average, bool maximum)
      : in(i), out(o), avg(average), max(maximum) {}
  void forward(const T* x, T* y, const Pass& p);
  void backward(const T* x, const T* y, const T* dy, T* dx, const Pass& p);
};

template <class T>
void GlobalPoolTrain<T>::forward(const T* x, T* y, const Pass& p) {
  const std::size_t hw = std::size_t(in.h) * std::size_t(in.w), c = std::size_t(in.c);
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
      if (avg) ys[ch] = sum / T(hw);
      if (max) ys[(avg ? c : 0) + ch] = best, arg[std::size_t(s) * c + ch] = at;
    }
  });
}

template <class T>
void GlobalPoolTrain<T>::backward(const T*, const T*, const T* dy, T* dx, const Pass& p) {
  if (!dx) return;
  const std::size_t hw = std::size_t(in.h) * std::size_t(in.w), c = std::size_t(in.c);
  parallel_samples(p, [&](int s) {
    T* d = dx + std::size_t(s) * in.size();
    const T* g = dy + std::size_t(s) * out.size();
    for (std::size_t i = 0; i < hw; ++i)
      for (std::size_t ch = 0; ch < c; ++ch) d[i * c + ch] = avg ? g[ch] / T(hw) : T(0);
    if (max)
      for (std::size_t ch = 0; ch < c; ++ch)
        d[std::size_t(arg[std::size_t(s) * c + ch]) * c + ch] += g[(avg ? c : 0) + ch];
  });
}

template <class T>
struct Trainable<GlobalAveragePool, T> : GlobalPoolTrain<T> {
  Trainable(DynShape i, DynShape o) : GlobalPoolTrain<T>(i, o, true, false) {}
};
template <class T>
struct Trainable<GlobalMaxPool, T> : GlobalPoolTrain<T> {
  Trainable(DynShape i, DynShape o) : GlobalPoolTrain<T>(i, o, false, true) {}
};
template <class T>
struct Trainable<GlobalAvgMaxPool, T> : GlobalPoolTrain<T> {
  Trainable(DynShape i, DynShape o) : GlobalPoolTrain<T>(i, o, true, true) {}
};

/// Inverted dropout with a seeded mask.
template <class T>
struct DropoutTrain : NoParams<T> {
  DynShape in, out;
  Buffer<T> mask;
  bool active = false;
  /// The rate used in training: the layer's own unless Trainer::set_dropout overrides it (a
  /// run-time hyper-parameter: inference ignores dropout, so the topology stays the same).
  double own_rate, rate;
  DropoutTrain(DynShape i, DynShape o, double r) : in(i), out(o), own_rate(r), rate(r) {}
  void forward(const T* x, T* y, const Pass& p);
  void backward(const T* x, const T* y, const T* dy, T* dx, const Pass& p);
};

template <class T>
void DropoutTrain<T>::forward(const T* x, T* y, const Pass& p) {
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

template <class T>
void DropoutTrain<T>::backward(const T*, const T*, const T* dy, T* dx, const Pass& p) {
  if (!dx) return;
  const std::size_t n = std::size_t(p.n) * in.size();
  for (std::size_t i = 0; i < n; ++i) dx[i] = active ? dy[i] * mask[i] : dy[i];
}

template <float R, class T>
struct Trainable<Dropout<R>, T> : DropoutTrain<T> {
  Trainable(DynShape i, DynShape o) : DropoutTrain<T>(i, o, double(R)) {}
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

#ifdef CACC_TRAIN_EXTERN
extern template struct cacc::train::MaxPoolTrain<float>;
extern template struct cacc::train::GlobalPoolTrain<float>;
extern template struct cacc::train::DropoutTrain<float>;
#endif
