#pragma once
/// \file
/// The training convolution as direct, register-blocked kernels with run-time sizes (the
/// inference kernel, kernels/conv2d_simd.hpp, has them at compile time), channels last, 'same'
/// padding, stride 1:
/// - forward: each tile keeps P output pixels of a row times NF filter vectors in registers and
///   broadcasts one input value per pixel and input channel against the Keras kernel's
///   contiguous filters;
/// - input gradient: the same kernel over the output gradient with the kernel turned by 180
///   degrees and its channels swapped (flip_kernel), padded on the other side;
/// - weight gradient: per kernel tap, CB input channels times NF filter vectors accumulated in
///   registers over every output pixel.
/// They replace im2col and Eigen's GEMM (whose outputs here are 32 to 128 columns wide, too narrow
/// for its kernel). Measured with bench/compare_pytorch_train.py (ThesisNet, batch 32, 2 threads,
/// 2026-12-18): 447 images/s with the GEMMs; 598 with the forward direct; 598-608 against
/// 531-558 (interleaved runs) with the input gradient too; 726-767 with all three.
///
/// Hand-written because no Debian library offers a direct convolution for channels-last float
/// and double training at these shapes (oneDNN would be a large dependency for three loop nests).
#include <xsimd/xsimd.hpp>

#include <algorithm>
#include <cstddef>

namespace cacc::train {

namespace detail {

/// x (h x wd x c) into the zero-padded (h + kh - 1) x (wd + kw - 1) x c `pad`, its first pixel at
/// (top, left); returns the padded width.
template <class T, class Scratch>
std::size_t pad_input(const T* x, std::size_t h, std::size_t wd, std::size_t c, int kh, int kw,
                      std::size_t top, std::size_t left, Scratch& pad) {
  const std::size_t hp = h + std::size_t(kh) - 1, wp = wd + std::size_t(kw) - 1;
  pad.assign(hp * wp * c, T(0));
  for (std::size_t r = 0; r < h; ++r)
    std::copy_n(x + r * wd * c, wd * c, pad.data() + ((r + top) * wp + left) * c);
  return wp;
}

/// P pixels x NF vectors of filters [f0, f0 + NF * lanes) of output row y from the padded input.
template <class T, int P, int NF>
[[gnu::always_inline]] inline void direct_tile(const T* __restrict xp, std::size_t wp_stride,
                                               std::size_t c, const T* __restrict w, int kh, int kw,
                                               std::size_t f, T* __restrict y) {
  using B = xsimd::batch<T>;
  constexpr std::size_t L = B::size;
  B acc[P][NF];
#pragma GCC unroll 16
  for (int p = 0; p < P; ++p)
#pragma GCC unroll 4
    for (int v = 0; v < NF; ++v) acc[p][v] = B(T(0));
  for (int r = 0; r < kh; ++r)
    for (int q = 0; q < kw; ++q) {
      const T* ip = xp + std::size_t(r) * wp_stride + std::size_t(q) * c;
      const T* wt = w + (std::size_t(r * kw + q) * c) * f;
      for (std::size_t ci = 0; ci < c; ++ci) {
        B wv[NF];
#pragma GCC unroll 4
        for (int v = 0; v < NF; ++v) wv[v] = B::load_unaligned(wt + ci * f + std::size_t(v) * L);
#pragma GCC unroll 16
        for (int p = 0; p < P; ++p) {
          const B xv(ip[std::size_t(p) * c + ci]);
#pragma GCC unroll 4
          for (int v = 0; v < NF; ++v) acc[p][v] = xsimd::fma(xv, wv[v], acc[p][v]);
        }
      }
    }
#pragma GCC unroll 16
  for (int p = 0; p < P; ++p)
#pragma GCC unroll 4
    for (int v = 0; v < NF; ++v)
      acc[p][v].store_unaligned(y + std::size_t(p) * f + std::size_t(v) * L);
}

/// Output pixels [x0, x1) of one row, all filters: full tiles of P pixels, then single pixels;
/// filters by two vectors, one vector, then one by one.
template <class T, int P>
void direct_row(const T* xp, std::size_t wp_stride, std::size_t c, const T* w, int kh, int kw,
                std::size_t f, T* y, std::size_t width) {
  constexpr std::size_t L = xsimd::batch<T>::size;
  auto pixels = [&]<int Q>(std::size_t x) {
    const T* ip = xp + x * c;
    T* op = y + x * f;
    std::size_t f0 = 0;
    for (; f0 + 2 * L <= f; f0 += 2 * L)
      direct_tile<T, Q, 2>(ip, wp_stride, c, w + f0, kh, kw, f, op + f0);
    for (; f0 + L <= f; f0 += L) direct_tile<T, Q, 1>(ip, wp_stride, c, w + f0, kh, kw, f, op + f0);
    for (; f0 < f; ++f0) // the filters past the last whole vector
      for (int p = 0; p < Q; ++p) {
        T s = 0;
        for (int r = 0; r < kh; ++r)
          for (int q = 0; q < kw; ++q) {
            const T* iq = ip + std::size_t(r) * wp_stride + (std::size_t(p) + std::size_t(q)) * c;
            const T* wt = w + (std::size_t(r * kw + q) * c) * f + f0;
            for (std::size_t ci = 0; ci < c; ++ci) s += iq[ci] * wt[ci * f];
          }
        op[std::size_t(p) * f + f0] = s;
      }
  };
  std::size_t x = 0;
  for (; x + P <= width; x += P) pixels.template operator()<P>(x);
  for (; x < width; ++x) pixels.template operator()<1>(x);
}

} // namespace detail

/// y (h x w x f) = the 'same' kh x kw convolution (cross-correlation, stride 1) of x (h x w x c)
/// with the Keras kernel w [kh][kw][c][f], no bias: output pixel (i, j) reads input rows
/// i - top .. i - top + kh - 1 (zero outside), columns alike from j - left. `pad` is scratch for
/// the zero-padded input, resized as needed.
template <class T, class Scratch>
void conv_direct(const T* x, std::size_t h, std::size_t wd, std::size_t c, const T* w, int kh,
                 int kw, std::size_t f, T* y, Scratch& pad, std::size_t top, std::size_t left) {
  const std::size_t wp = detail::pad_input(x, h, wd, c, kh, kw, top, left, pad);
  // Enough registers for 8 pixels x 2 vectors with 512-bit vectors (32 of them), 4 otherwise.
  constexpr int P = sizeof(xsimd::batch<T>) >= 64 ? 8 : 4;
  for (std::size_t r = 0; r < h; ++r)
    detail::direct_row<T, P>(pad.data() + r * wp * c, wp * c, c, w, kh, kw, f, y + r * wd * f, wd);
}

namespace detail {

/// CB input channels x NF filter vectors of one kernel tap's weight gradient, summed over every
/// output pixel: gw[c][f] += sum over pixels of xpad[pixel + tap][c] * dy[pixel][f].
template <class T, int CB, int NF>
[[gnu::always_inline]] inline void weight_grad_tile(const T* __restrict xp, std::size_t wp_stride,
                                                    std::size_t c, const T* __restrict dy,
                                                    std::size_t h, std::size_t wd, std::size_t f,
                                                    T* __restrict gw) {
  using B = xsimd::batch<T>;
  constexpr std::size_t L = B::size;
  B acc[CB][NF];
#pragma GCC unroll 16
  for (int i = 0; i < CB; ++i)
#pragma GCC unroll 4
    for (int v = 0; v < NF; ++v)
      acc[i][v] = B::load_unaligned(gw + std::size_t(i) * f + std::size_t(v) * L);
  for (std::size_t r = 0; r < h; ++r) {
    const T* xr = xp + r * wp_stride;
    const T* gr = dy + r * wd * f;
    for (std::size_t x = 0; x < wd; ++x) {
      B gv[NF];
#pragma GCC unroll 4
      for (int v = 0; v < NF; ++v) gv[v] = B::load_unaligned(gr + x * f + std::size_t(v) * L);
#pragma GCC unroll 16
      for (int i = 0; i < CB; ++i) {
        const B xv(xr[x * c + std::size_t(i)]);
#pragma GCC unroll 4
        for (int v = 0; v < NF; ++v) acc[i][v] = xsimd::fma(xv, gv[v], acc[i][v]);
      }
    }
  }
#pragma GCC unroll 16
  for (int i = 0; i < CB; ++i)
#pragma GCC unroll 4
    for (int v = 0; v < NF; ++v)
      acc[i][v].store_unaligned(gw + std::size_t(i) * f + std::size_t(v) * L);
}

} // namespace detail

/// The weight gradient of a 'same' convolution (Keras padding), added to gw [kh][kw][c][f]: for
/// every tap, the sum over output pixels of the padded input there times dy (h x w x f). `pad` is
/// scratch for the zero-padded input.
template <class T, class Scratch>
void conv_direct_weight_grad_add(const T* x, std::size_t h, std::size_t wd, std::size_t c,
                                 const T* dy, int kh, int kw, std::size_t f, T* gw, Scratch& pad) {
  const std::size_t wp =
      detail::pad_input(x, h, wd, c, kh, kw, std::size_t(kh / 2), std::size_t(kw / 2), pad);
  constexpr std::size_t L = xsimd::batch<T>::size;
  constexpr int CB = sizeof(xsimd::batch<T>) >= 64 ? 8 : 4; // accumulators CB x 2 vectors
  for (int r = 0; r < kh; ++r)
    for (int q = 0; q < kw; ++q) {
      const T* xp = pad.data() + (std::size_t(r) * wp + std::size_t(q)) * c;
      T* g = gw + std::size_t(r * kw + q) * c * f;
      auto channels = [&]<int Q>(std::size_t c0) {
        std::size_t f0 = 0;
        for (; f0 + 2 * L <= f; f0 += 2 * L)
          detail::weight_grad_tile<T, Q, 2>(xp + c0, wp * c, c, dy + f0, h, wd, f, g + c0 * f + f0);
        for (; f0 + L <= f; f0 += L)
          detail::weight_grad_tile<T, Q, 1>(xp + c0, wp * c, c, dy + f0, h, wd, f, g + c0 * f + f0);
        for (; f0 < f; ++f0) // the filters past the last whole vector
          for (int i = 0; i < Q; ++i) {
            T s = 0;
            for (std::size_t yy = 0; yy < h; ++yy)
              for (std::size_t xx = 0; xx < wd; ++xx)
                s += xp[(yy * wp + xx) * c + c0 + std::size_t(i)] * dy[(yy * wd + xx) * f + f0];
            g[(c0 + std::size_t(i)) * f + f0] += s;
          }
      };
      std::size_t c0 = 0;
      for (; c0 + CB <= c; c0 += CB) channels.template operator()<CB>(c0);
      for (; c0 < c; ++c0) channels.template operator()<1>(c0);
    }
}

/// The forward pass of a 'same' convolution as Keras pads it (kh / 2 rows above).
template <class T, class Scratch>
void conv_direct_forward(const T* x, std::size_t h, std::size_t wd, std::size_t c, const T* w,
                         int kh, int kw, std::size_t f, T* y, Scratch& pad) {
  conv_direct(x, h, wd, c, w, kh, kw, f, y, pad, std::size_t(kh / 2), std::size_t(kw / 2));
}

/// Its input gradient: dx (h x w x c) from dy (h x w x f) is the convolution of dy with the
/// kernel turned by 180 degrees and its channels swapped, `flipped` [kh][kw][f][c] (see
/// flip_kernel), padded by what the forward left on the other side.
template <class T, class Scratch>
void conv_direct_input_grad(const T* dy, std::size_t h, std::size_t wd, std::size_t f,
                            const T* flipped, int kh, int kw, std::size_t c, T* dx, Scratch& pad) {
  conv_direct(dy, h, wd, f, flipped, kh, kw, c, dx, pad, std::size_t(kh - 1 - kh / 2),
              std::size_t(kw - 1 - kw / 2));
}

/// flipped[kh-1-r][kw-1-q][f][c] = w[r][q][c][f].
template <class T>
void flip_kernel(const T* w, int kh, int kw, std::size_t c, std::size_t f, T* flipped) {
  for (int r = 0; r < kh; ++r)
    for (int q = 0; q < kw; ++q) {
      const T* src = w + std::size_t(r * kw + q) * c * f;
      T* dst = flipped + std::size_t((kh - 1 - r) * kw + (kw - 1 - q)) * f * c;
      for (std::size_t ci = 0; ci < c; ++ci)
        for (std::size_t fi = 0; fi < f; ++fi) dst[fi * c + ci] = src[ci * f + fi];
    }
}

} // namespace cacc::train
