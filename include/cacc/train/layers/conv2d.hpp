#pragma once
/// \file
/// Conv2D and Conv1D for training, samples split over the pool's threads: the forward pass, the
/// weight gradient and (where the input channels fill a vector) the input gradient by the direct
/// kernels of train/conv_direct.hpp, the remaining input gradients by a GEMM (train/gemm.hpp)
/// and col2im; weight gradients reduced in chunk order. Nothing of a sample is kept between the
/// passes but the activations (an im2col matrix would be n x hw x kkc, the largest buffer of a
/// training run).
#include "cacc/layers/conv2d.hpp"
#include "cacc/train/conv_direct.hpp"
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
  std::vector<Buffer<T>> part_w, part_b, dcols, grad, scratch; // per chunk of the batch
  Buffer<T> flipped; // the kernel turned for the input gradient [kh][kw][f][c]

  ConvTrain(DynShape i, DynShape o, int kernel_h, int kernel_w, Act a)
      : in(i), out(o), kh(kernel_h), kw(kernel_w), act(a),
        kkc(std::size_t(kernel_h) * std::size_t(kernel_w) * std::size_t(i.c)),
        hw(std::size_t(i.h) * std::size_t(i.w)), f(std::size_t(o.c)), w(kkc * f), b(f),
        gw(w.size()), gb(f) {}

  std::vector<Buffer<T>*> params() { return {&w, &b}; }
  std::vector<Buffer<T>*> grads() { return {&gw, &gb}; }

  void col2im(const T* c, T* dx) const;
  void forward(const T* x, T* y, const Pass& p);
  void backward(const T* x, const T* y, const T* dy, T* dx, const Pass& p);
};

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
  scratch.resize(std::size_t(p.pool->threads()));
  p.pool->for_ranges(std::size_t(p.n), [&](int chunk, std::size_t lo, std::size_t hi) {
    for (std::size_t s = lo; s < hi; ++s) {
      T* ys = y + s * out.size();
      conv_direct_forward(x + s * in.size(), std::size_t(in.h), std::size_t(in.w),
                          std::size_t(in.c), w.data(), kh, kw, f, ys, scratch[std::size_t(chunk)]);
      add_bias_act(act, ys, b.data(), hw, f);
    }
  });
}

template <class T>
void ConvTrain<T>::backward(const T* x, const T* y, const T* dy, T* dx, const Pass& p) {
  const int chunks = std::min(p.pool->threads(), std::max(p.n, 1));
  part_w.resize(std::size_t(chunks)), part_b.resize(std::size_t(chunks)),
      dcols.resize(std::size_t(chunks)), grad.resize(std::size_t(chunks));
  scratch.resize(std::size_t(std::max(chunks, p.pool->threads())));
  // The input gradient by the direct kernel where the input channels fill a vector (below that
  // its scalar remainder would be slower than the GEMM and col2im).
  const bool direct_dx = dx && std::size_t(in.c) >= xsimd::batch<T>::size;
  if (direct_dx) {
    flipped.resize(w.size());
    flip_kernel(w.data(), kh, kw, std::size_t(in.c), f, flipped.data());
  }
  p.pool->for_ranges(std::size_t(p.n), [&](int c, std::size_t lo, std::size_t hi) {
    auto& pw = part_w[std::size_t(c)];
    auto& pb = part_b[std::size_t(c)];
    auto& g = grad[std::size_t(c)];
    auto& pad = scratch[std::size_t(c)]; // one sample's padded input
    pw.assign(w.size(), T(0)), pb.assign(f, T(0));
    if (!direct_dx) dcols[std::size_t(c)].resize(hw * kkc); // else: the padded output gradient
    g.resize(hw * f);
    for (std::size_t s = lo; s < hi; ++s) {
      act_grad(act, dy + s * out.size(), y + s * out.size(), g.data(), hw * f);
      conv_direct_weight_grad_add(x + s * in.size(), std::size_t(in.h), std::size_t(in.w),
                                  std::size_t(in.c), g.data(), kh, kw, f, pw.data(), pad);
      add_column_sums(g.data(), pb.data(), hw, f);
      if (direct_dx) {
        conv_direct_input_grad(g.data(), std::size_t(in.h), std::size_t(in.w), f, flipped.data(),
                               kh, kw, std::size_t(in.c), dx + s * in.size(),
                               dcols[std::size_t(c)]);
      } else if (dx) {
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
