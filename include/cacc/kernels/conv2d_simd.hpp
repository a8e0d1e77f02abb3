#pragma once
/// \file
/// Register-blocked 2-D convolution with xsimd. Vectorised over output channels (the Keras kernel
/// layout [kh][kw][cin][cout] makes those contiguous); each tile keeps PH x PW output pixels times
/// V channel vectors in registers and broadcasts one input value per pixel and input channel.
/// Tile sizes come from a small cost model of the FMA and load ports, at compile time.
#include "cacc/core/activation.hpp"
#include "cacc/core/layout.hpp"

#include <xsimd/xsimd.hpp>

#include <cstddef>

namespace cacc::kernels::simd {

struct Tile {
  int ph = 1, pw = 1, v = 1;
};

/// Estimated cycles per input-channel step of a whole layer for a tiling (2 FMA and 2 load ports,
/// 4-cycle FMA latency), summed over full and remainder tiles.
constexpr double tiling_cost(int h, int w, int nvec, Tile t) {
  auto tile_cost = [](int ph, int pw, int v) {
    double fma = ph * pw * v / 2.0, loads = (ph * pw + v) / 2.0, lat = 4.0;
    double c = fma > loads ? fma : loads;
    return (c > lat ? c : lat) + 1.0; // + loop overhead
  };
  double total = 0;
  const int hs[2] = {h / t.ph, 1}, ws[2] = {w / t.pw, 1};
  const int vs[2] = {nvec / t.v, 1};
  for (int a = 0; a < 2; ++a)
    for (int b = 0; b < 2; ++b)
      for (int c = 0; c < 2; ++c) {
        const int rows = a == 0 ? t.ph : h % t.ph, cols = b == 0 ? t.pw : w % t.pw;
        const int vv = c == 0 ? t.v : nvec % t.v;
        if (!rows || !cols || !vv) continue;
        total += double(hs[a] * ws[b] * vs[c]) * tile_cost(rows, cols, vv);
      }
  return total;
}

constexpr Tile choose_tile(int h, int w, int nvec, int registers) {
  Tile best{};
  double best_cost = 1e300;
  for (int v = 1; v <= nvec && v <= 8; ++v)
    for (int ph = 1; ph <= h && ph <= 4; ++ph)
      for (int pw = 1; pw <= w && pw <= 16; ++pw) {
        if (ph * pw * v + v + 1 > registers) continue;
        const double c = tiling_cost(h, w, nvec, Tile{ph, pw, v});
        if (c < best_cost) best_cost = c, best = Tile{ph, pw, v};
      }
  return best;
}

/// One tile. `in` points at the input pixel under kernel tap (0, 0) of the tile's first output
/// pixel, `w`, `bias`, `es`, `et` at the tile's first output channel, `out` at its first output.
template <class B, Layout I, Layout O, int KH, int KW, int PH, int PW, int V, Act A, bool Epi>
[[gnu::always_inline]] inline void conv_tile(const float* __restrict in, const float* __restrict w,
                                             const float* __restrict bias, const float* es,
                                             const float* et, float* __restrict out) noexcept {
  constexpr int L = int(B::size);
  constexpr int P = PH * PW;
  constexpr std::size_t irow = std::size_t(I.row()) * I.cs;
  constexpr std::size_t orow = std::size_t(O.row()) * O.cs;
  B acc[P][V];
#pragma GCC unroll 16
  for (int v = 0; v < V; ++v) {
    const B b = B::load_aligned(bias + v * L);
#pragma GCC unroll 64
    for (int p = 0; p < P; ++p) acc[p][v] = b;
  }
  for (int kh = 0; kh < KH; ++kh) {
    for (int kw = 0; kw < KW; ++kw) {
      const float* ip = in + kh * irow + std::size_t(kw) * I.cs;
      const float* wp = w + std::size_t(kh * KW + kw) * I.c * O.cs;
#pragma GCC unroll 4
      for (int ci = 0; ci < I.c; ++ci) {
        B wv[V];
#pragma GCC unroll 16
        for (int v = 0; v < V; ++v) wv[v] = B::load_aligned(wp + std::size_t(ci) * O.cs + v * L);
#pragma GCC unroll 16
        for (int ph = 0; ph < PH; ++ph)
#pragma GCC unroll 16
          for (int pw = 0; pw < PW; ++pw) {
            const B x(ip[ph * irow + std::size_t(pw) * I.cs + ci]);
#pragma GCC unroll 16
            for (int v = 0; v < V; ++v)
              acc[ph * PW + pw][v] = xsimd::fma(x, wv[v], acc[ph * PW + pw][v]);
          }
      }
    }
  }
#pragma GCC unroll 16
  for (int v = 0; v < V; ++v) {
    B s(0.0f), t(0.0f);
    if constexpr (Epi) s = B::load_aligned(es + v * L), t = B::load_aligned(et + v * L);
#pragma GCC unroll 16
    for (int ph = 0; ph < PH; ++ph)
#pragma GCC unroll 16
      for (int pw = 0; pw < PW; ++pw) {
        B y = acc[ph * PW + pw][v];
        if constexpr (A == Act::relu) y = xsimd::max(y, B(0.0f));
        if constexpr (Epi) y = xsimd::fma(y, s, t);
        y.store_aligned(out + ph * orow + std::size_t(pw) * O.cs + v * L);
      }
  }
}

/// Tiles rows [y0, y1) x all columns x vectors [v0, v0 + V * count) with PH x PW x V tiles, and
/// the column remainder with PH x (w % PW).
template <class B, Layout I, Layout O, int KH, int KW, int PH, int PW, int V, Act A, bool Epi>
inline void conv_rows(const float* in, const float* w, const float* b, const float* es,
                      const float* et, float* out, int y0, int y1, int v0, int count) noexcept {
  constexpr int L = int(B::size);
  constexpr int RW = O.w % PW;
  for (int vb = 0; vb < count; ++vb) {
    const int co = (v0 + vb * V) * L;
    for (int y = y0; y < y1; y += PH) {
      int x = 0;
      for (; x + PW <= O.w; x += PW)
        conv_tile<B, I, O, KH, KW, PH, PW, V, A, Epi>(in + I.at(y - KH / 2, x - KW / 2), w + co,
                                                      b + co, es + co, et + co,
                                                      out + O.at(y, x) + co);
      if constexpr (RW > 0)
        conv_tile<B, I, O, KH, KW, PH, RW, V, A, Epi>(in + I.at(y - KH / 2, x - KW / 2), w + co,
                                                      b + co, es + co, et + co,
                                                      out + O.at(y, x) + co);
    }
  }
}

template <class Backend, Layout I, Layout O, int KH, int KW, Act A, bool Epi>
void conv2d(const float* in, const float* w, const float* b, const float* es, const float* et,
            float* out) noexcept {
  using B = typename Backend::batch;
  constexpr int L = Backend::lanes;
  static_assert(O.cs % L == 0, "conv2d_simd: output channel stride must be a multiple of lanes");
  static_assert(I.pad >= KH / 2 && I.pad >= KW / 2, "conv2d input needs a halo of K / 2");
  constexpr int nvec = O.cs / L;
  constexpr Tile t = choose_tile(O.h, O.w, nvec, Backend::registers);
  constexpr int RH = O.h % t.ph, RV = nvec % t.v;
  constexpr int yfull = O.h - RH, vfull = nvec / t.v;
  conv_rows<B, I, O, KH, KW, t.ph, t.pw, t.v, A, Epi>(in, w, b, es, et, out, 0, yfull, 0, vfull);
  if constexpr (RH > 0)
    conv_rows<B, I, O, KH, KW, RH, t.pw, t.v, A, Epi>(in, w, b, es, et, out, yfull, O.h, 0, vfull);
  if constexpr (RV > 0) {
    conv_rows<B, I, O, KH, KW, t.ph, t.pw, RV, A, Epi>(in, w, b, es, et, out, 0, yfull, vfull * t.v,
                                                       1);
    if constexpr (RH > 0)
      conv_rows<B, I, O, KH, KW, RH, t.pw, RV, A, Epi>(in, w, b, es, et, out, yfull, O.h,
                                                       vfull * t.v, 1);
  }
}

} // namespace cacc::kernels::simd
