#pragma once
/// \file
/// Conv2D and Conv1D for training: im2col per sample, one GEMM (train/gemm.hpp) per sample forward
/// and two backward, samples split over the pool's threads; weight gradients reduced in chunk
/// order.
#include "cacc/layers/conv2d.hpp"
#include "cacc/train/gemm.hpp"
#include "cacc/train/layers/common.hpp"

#include <algorithm>
#include <cstring>

namespace cacc::train {

/// A KH x KW convolution ('same', stride 1) over H x W x C samples.
template <int F, int KH, int KW, Act A, class T>
struct TrainableConv {
  DynShape in, out;
  std::size_t kkc, hw;
  Buffer<T> w, b, gw, gb;
  Buffer<T> cols; // [n][hw][kkc], kept from forward for backward
  std::vector<Buffer<T>> part_w, part_b, dcols, grad; // per chunk of the batch

  TrainableConv(DynShape i, DynShape o)
      : in(i), out(o), kkc(std::size_t(KH) * KW * i.c), hw(std::size_t(i.h) * i.w), w(kkc * F),
        b(F), gw(w.size()), gb(F) {}

  std::vector<Buffer<T>*> params() { return {&w, &b}; }
  std::vector<Buffer<T>*> grads() { return {&gw, &gb}; }

  void im2col(const T* x, T* c) const {
    for (int y = 0; y < in.h; ++y)
      for (int xx = 0; xx < in.w; ++xx) {
        T* row = c + (std::size_t(y) * in.w + xx) * kkc;
        for (int kh = 0; kh < KH; ++kh) {
          const int iy = y + kh - KH / 2;
          for (int kw = 0; kw < KW; ++kw) {
            const int ix = xx + kw - KW / 2;
            T* dst = row + std::size_t(kh * KW + kw) * in.c;
            if (iy < 0 || iy >= in.h || ix < 0 || ix >= in.w)
              std::fill_n(dst, in.c, T(0));
            else
              std::copy_n(x + (std::size_t(iy) * in.w + ix) * in.c, in.c, dst);
          }
        }
      }
  }
  void col2im(const T* c, T* dx) const {
    std::fill_n(dx, in.size(), T(0));
    for (int y = 0; y < in.h; ++y)
      for (int xx = 0; xx < in.w; ++xx) {
        const T* row = c + (std::size_t(y) * in.w + xx) * kkc;
        for (int kh = 0; kh < KH; ++kh) {
          const int iy = y + kh - KH / 2;
          if (iy < 0 || iy >= in.h) continue;
          for (int kw = 0; kw < KW; ++kw) {
            const int ix = xx + kw - KW / 2;
            if (ix < 0 || ix >= in.w) continue;
            const T* src = row + std::size_t(kh * KW + kw) * in.c;
            T* d = dx + (std::size_t(iy) * in.w + ix) * in.c;
            for (int ch = 0; ch < in.c; ++ch) d[ch] += src[ch];
          }
        }
      }
  }

  void forward(const T* x, T* y, const Pass& p) {
    cols.resize(std::size_t(p.n) * hw * kkc);
    p.pool->for_ranges(std::size_t(p.n), [&](int, std::size_t lo, std::size_t hi) {
      for (std::size_t s = lo; s < hi; ++s) {
        T* c = cols.data() + s * hw * kkc;
        im2col(x + s * in.size(), c);
        T* ys = y + s * out.size();
        gemm_nn(c, w.data(), ys, hw, kkc, std::size_t(F));
        add_bias_act<A>(ys, b.data(), hw, std::size_t(F));
      }
    });
  }

  void backward(const T*, const T* y, const T* dy, T* dx, const Pass& p) {
    const int chunks = std::min(p.pool->threads(), std::max(p.n, 1));
    part_w.resize(std::size_t(chunks)), part_b.resize(std::size_t(chunks)),
        dcols.resize(std::size_t(chunks)), grad.resize(std::size_t(chunks));
    p.pool->for_ranges(std::size_t(p.n), [&](int c, std::size_t lo, std::size_t hi) {
      auto& pw = part_w[std::size_t(c)];
      auto& pb = part_b[std::size_t(c)];
      auto& g = grad[std::size_t(c)];
      pw.assign(w.size(), T(0)), pb.assign(F, T(0));
      dcols[std::size_t(c)].resize(hw * kkc);
      g.resize(hw * std::size_t(F));
      for (std::size_t s = lo; s < hi; ++s) {
        act_grad<A>(dy + s * out.size(), y + s * out.size(), g.data(), hw * std::size_t(F));
        gemm_tn_add(cols.data() + s * hw * kkc, g.data(), pw.data(), kkc, hw, std::size_t(F));
        add_column_sums(g.data(), pb.data(), hw, std::size_t(F));
        if (dx) {
          gemm_nt(g.data(), w.data(), dcols[std::size_t(c)].data(), hw, std::size_t(F), kkc);
          col2im(dcols[std::size_t(c)].data(), dx + s * in.size());
        }
      }
    });
    for (int c = 0; c < chunks; ++c)
      for (std::size_t k = 0; k < w.size(); ++k) gw[k] += part_w[std::size_t(c)][k];
    for (int c = 0; c < chunks; ++c)
      for (int k = 0; k < F; ++k) gb[std::size_t(k)] += part_b[std::size_t(c)][std::size_t(k)];
  }
};

template <int F, int K, Act A, class T>
struct Trainable<Conv2D<F, K, A>, T> : TrainableConv<F, K, K, A, T> {
  using TrainableConv<F, K, K, A, T>::TrainableConv;
};
template <int F, int K, Act A, class T>
struct Trainable<Conv1D<F, K, A>, T> : TrainableConv<F, 1, K, A, T> {
  using TrainableConv<F, 1, K, A, T>::TrainableConv;
};

} // namespace cacc::train
