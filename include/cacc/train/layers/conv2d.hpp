#pragma once
/// \file
/// Conv2D and Conv1D for training: im2col per sample, one GEMM (train/gemm.hpp) per sample forward
/// and two backward, samples split over the pool's threads; weight gradients reduced in chunk
/// order. A training forward keeps every sample's im2col for the backward pass (n x hw x kkc, the
/// largest buffer of a training run); an evaluation forward uses one per thread, and a backward
/// after it builds them again, so evaluating a batch costs no more memory than its activations.
#include "cacc/layers/conv2d.hpp"
#include "cacc/train/gemm.hpp"
#include "cacc/train/layers/common.hpp"

#include <algorithm>
#include <cstring>

namespace cacc::train {

/// A KH x KW convolution ('same', stride 1) of out.c filters over H x W x C samples. Its sizes
/// and activation are run-time values, so one instantiation per element type serves every
/// network (train/instantiate.hpp).
template <class T>
struct ConvTrain {
  DynShape in, out;
  int kh, kw;
  Act act;
  std::size_t kkc, hw, f;
  Buffer<T> w, b, gw, gb;
  Buffer<T> cols;       // [n][hw][kkc], kept from a training forward for backward
  std::size_t kept = 0; // samples whose im2col cols holds
  std::vector<Buffer<T>> part_w, part_b, dcols, grad, scratch; // per chunk of the batch

  ConvTrain(DynShape i, DynShape o, int kernel_h, int kernel_w, Act a)
      : in(i), out(o), kh(kernel_h), kw(kernel_w), act(a),
        kkc(std::size_t(kernel_h) * std::size_t(kernel_w) * std::size_t(i.c)),
        hw(std::size_t(i.h) * std::size_t(i.w)), f(std::size_t(o.c)), w(kkc * f), b(f),
        gw(w.size()), gb(f) {}

  std::vector<Buffer<T>*> params() { return {&w, &b}; }
  std::vector<Buffer<T>*> grads() { return {&gw, &gb}; }

  void im2col(const T* x, T* c) const;
  void col2im(const T* c, T* dx) const;
  void forward(const T* x, T* y, const Pass& p);
  void backward(const T* x, const T* y, const T* dy, T* dx, const Pass& p);
};

template <class T>
void ConvTrain<T>::im2col(const T* x, T* c) const {
  for (int y = 0; y < in.h; ++y)
    for (int xx = 0; xx < in.w; ++xx) {
      T* row = c + (std::size_t(y) * std::size_t(in.w) + std::size_t(xx)) * kkc;
      for (int r = 0; r < kh; ++r) {
        const int iy = y + r - kh / 2;
        for (int q = 0; q < kw; ++q) {
          const int ix = xx + q - kw / 2;
          T* dst = row + std::size_t(r * kw + q) * std::size_t(in.c);
          if (iy < 0 || iy >= in.h || ix < 0 || ix >= in.w)
            std::fill_n(dst, in.c, T(0));
          else
            std::copy_n(x + (std::size_t(iy) * std::size_t(in.w) + std::size_t(ix)) *
                                std::size_t(in.c),
                        in.c, dst);
        }
      }
    }
}

template <class T>
void ConvTrain<T>::col2im(const T* c, T* dx) const {
  std::fill_n(dx, in.size(), T(0));
  for (int y = 0; y < in.h; ++y)
    for (int xx = 0; xx < in.w; ++xx) {
      const T* row = c + (std::size_t(y) * std::size_t(in.w) + std::size_t(xx)) * kkc;
      for (int r = 0; r < kh; ++r) {
        const int iy = y + r - kh / 2;
        if (iy < 0 || iy >= in.h) continue;
        for (int q = 0; q < kw; ++q) {
          const int ix = xx + q - kw / 2;
          if (ix < 0 || ix >= in.w) continue;
          const T* src = row + std::size_t(r * kw + q) * std::size_t(in.c);
          T* d = dx + (std::size_t(iy) * std::size_t(in.w) + std::size_t(ix)) * std::size_t(in.c);
          for (int ch = 0; ch < in.c; ++ch) d[ch] += src[ch];
        }
      }
    }
}

template <class T>
void ConvTrain<T>::forward(const T* x, T* y, const Pass& p) {
  const bool keep = p.training;
  kept = keep ? std::size_t(p.n) : 0;
  if (keep)
    cols.resize(std::size_t(p.n) * hw * kkc);
  else
    scratch.resize(std::size_t(p.pool->threads()));
  p.pool->for_ranges(std::size_t(p.n), [&](int chunk, std::size_t lo, std::size_t hi) {
    if (!keep) scratch[std::size_t(chunk)].resize(hw * kkc);
    for (std::size_t s = lo; s < hi; ++s) {
      T* c = keep ? cols.data() + s * hw * kkc : scratch[std::size_t(chunk)].data();
      im2col(x + s * in.size(), c);
      T* ys = y + s * out.size();
      gemm_nn(c, w.data(), ys, hw, kkc, f);
      add_bias_act(act, ys, b.data(), hw, f);
    }
  });
}

template <class T>
void ConvTrain<T>::backward(const T* x, const T* y, const T* dy, T* dx, const Pass& p) {
  const int chunks = std::min(p.pool->threads(), std::max(p.n, 1));
  const bool rebuild = kept != std::size_t(p.n); // after an evaluation forward
  part_w.resize(std::size_t(chunks)), part_b.resize(std::size_t(chunks)),
      dcols.resize(std::size_t(chunks)), grad.resize(std::size_t(chunks));
  if (rebuild) scratch.resize(std::size_t(std::max(chunks, p.pool->threads())));
  p.pool->for_ranges(std::size_t(p.n), [&](int c, std::size_t lo, std::size_t hi) {
    auto& pw = part_w[std::size_t(c)];
    auto& pb = part_b[std::size_t(c)];
    auto& g = grad[std::size_t(c)];
    pw.assign(w.size(), T(0)), pb.assign(f, T(0));
    dcols[std::size_t(c)].resize(hw * kkc);
    g.resize(hw * f);
    if (rebuild) scratch[std::size_t(c)].resize(hw * kkc);
    for (std::size_t s = lo; s < hi; ++s) {
      act_grad(act, dy + s * out.size(), y + s * out.size(), g.data(), hw * f);
      const T* cs = nullptr;
      if (rebuild) {
        im2col(x + s * in.size(), scratch[std::size_t(c)].data());
        cs = scratch[std::size_t(c)].data();
      } else {
        cs = cols.data() + s * hw * kkc;
      }
      gemm_tn_add(cs, g.data(), pw.data(), kkc, hw, f);
      add_column_sums(g.data(), pb.data(), hw, f);
      if (dx) {
        gemm_nt(g.data(), w.data(), dcols[std::size_t(c)].data(), hw, f, kkc);
        col2im(dcols[std::size_t(c)].data(), dx + s * in.size());
      }
    }
  });
  for (int c = 0; c < chunks; ++c)
    for (std::size_t k = 0; k < w.size(); ++k) gw[k] += part_w[std::size_t(c)][k];
  for (int c = 0; c < chunks; ++c)
    for (std::size_t k = 0; k < f; ++k) gb[k] += part_b[std::size_t(c)][k];
}

template <int F, int K, Act A, class T>
struct Trainable<Conv2D<F, K, A>, T> : ConvTrain<T> {
  Trainable(DynShape i, DynShape o) : ConvTrain<T>(i, o, K, K, A) {}
};
template <int F, int K, Act A, class T>
struct Trainable<Conv1D<F, K, A>, T> : ConvTrain<T> {
  Trainable(DynShape i, DynShape o) : ConvTrain<T>(i, o, 1, K, A) {}
};

} // namespace cacc::train

#ifdef CACC_TRAIN_EXTERN
extern template struct cacc::train::ConvTrain<float>;
#endif
