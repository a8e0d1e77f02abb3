#pragma once
/// \file
/// 3 x 3 convolution (stride 1, 'same') by Winograd's minimal filtering F(2 x 2, 3 x 3) (Lavin
/// and Gray, "Fast Algorithms for Convolutional Neural Networks", CVPR 2016): each 2 x 2 block of
/// outputs comes from a 4 x 4 input patch with 16 multiplications per input channel and filter
/// instead of 36, so the five 3 x 3 convolutions of ThesisNet (76 of its 81 MFLOP) need 2.25 x
/// fewer multiply-adds. Hand-written because no library in Debian offers it for cacc's layout
/// (channels-last with a zero halo, channel stride a multiple of the SIMD width, weights packed
/// once at load time) without a copy in and out of every layer.
///
/// Per block of tile rows (sized so that its transformed inputs and products stay in L2):
///  1. input transform V = B^T d B of every 4 x 4 patch, vectorised over input channels;
///  2. 16 small matrix products M[e] = V[e] U[e] (tiles x input channels times input channels x
///     output channels), register-blocked like the direct kernel (tiles x channel vectors);
///  3. output transform Y = A^T M A, then bias, ReLU and a fused BatchNorm epilogue, as the direct
///     kernel applies them.
/// The filter transform U = G g G^T runs once, in double precision, when weights are packed.
#include "cacc/core/activation.hpp"
#include "cacc/core/layout.hpp"
#include "cacc/kernels/conv2d_simd.hpp"

#include <xsimd/xsimd.hpp>

#include <cstddef>

namespace cacc::kernels::winograd {

/// How a layer is cut: `rows` tile rows per block, `tiles` 2 x 2 tiles per block, `cp` the
/// channel stride of the transformed inputs (input channels rounded up to the SIMD width). The 16
/// planes of V and M lie `vplane` and `mplane` floats apart: one cache line more than they hold,
/// so that the 16 loads or stores of one tile do not all fall into one L1 set (planes a power of
/// two apart did: the input transform ran at a third of its speed).
struct Plan {
  int rows = 1, tiles = 1, cp = 1;
  std::size_t vplane = 1, mplane = 1;
  std::size_t vsize = 1, msize = 1; ///< floats of the transformed-input and product buffers
};

/// Floats a block's transformed inputs or products may take (128 KiB each, well inside L2).
inline constexpr std::size_t block_floats = 32768;

template <Layout I, Layout O, int Lanes>
constexpr Plan plan() {
  Plan p;
  p.cp = round_up(I.c, Lanes);
  const int nt = O.w / 2, nty = O.h / 2;
  const int wide = p.cp > O.cs ? p.cp : O.cs;
  p.rows = 1;
  for (int r = nty; r >= 1; --r)
    if (nty % r == 0 && std::size_t(16) * r * nt * wide <= block_floats) {
      p.rows = r;
      break;
    }
  p.tiles = p.rows * nt;
  p.vplane = std::size_t(p.tiles) * p.cp + 16;
  p.mplane = std::size_t(p.tiles) * O.cs + 16;
  p.vsize = 16 * p.vplane;
  p.msize = 16 * p.mplane;
  return p;
}

/// Whether a 3 x 3 layer runs this way: even output sides (whole 2 x 2 tiles), enough input
/// channels for the transforms to pay (below 16 the direct kernel is as fast) and SIMD-aligned
/// channel strides.
template <Layout I, Layout O, int KH, int KW, int Lanes>
constexpr bool applies() {
  return Lanes > 1 && KH == 3 && KW == 3 && O.h % 2 == 0 && O.w % 2 == 0 && I.c >= 16 &&
         I.cs % Lanes == 0 && O.cs % Lanes == 0 && I.pad >= 1;
}

/// U[e][c][k] = (G g G^T)[e] for the packed kernel w [3][3][cin][cs] (k < cs; padding columns
/// stay zero). G = [[1, 0, 0], [1/2, 1/2, 1/2], [1/2, -1/2, 1/2], [0, 0, 1]].
inline void transform_filter(const float* w, int cin, int cs, float* u) {
  for (int c = 0; c < cin; ++c)
    for (int k = 0; k < cs; ++k) {
      double g[3][3], t[4][3];
      for (int a = 0; a < 3; ++a)
        for (int b = 0; b < 3; ++b) g[a][b] = w[(std::size_t(a * 3 + b) * cin + c) * cs + k];
      for (int b = 0; b < 3; ++b) {
        t[0][b] = g[0][b];
        t[1][b] = 0.5 * (g[0][b] + g[1][b] + g[2][b]);
        t[2][b] = 0.5 * (g[0][b] - g[1][b] + g[2][b]);
        t[3][b] = g[2][b];
      }
      for (int i = 0; i < 4; ++i) {
        const double r[4] = {t[i][0], 0.5 * (t[i][0] + t[i][1] + t[i][2]),
                             0.5 * (t[i][0] - t[i][1] + t[i][2]), t[i][2]};
        for (int j = 0; j < 4; ++j) u[(std::size_t(i * 4 + j) * cin + c) * cs + k] = float(r[j]);
      }
    }
}

/// V = B^T d B for the tiles of one block, B^T = [[1, 0, -1, 0], [0, 1, 1, 0], [0, -1, 1, 0],
/// [0, 1, 0, -1]]; v[e * vplane + t * cp + c].
template <class B, Layout I, Layout O, Plan P>
inline void transform_input(const float* __restrict in, int ty0, float* __restrict v) noexcept {
  constexpr int L = int(B::size), nt = O.w / 2;
  constexpr std::size_t prow = std::size_t(I.row()) * I.cs;
  for (int t = 0; t < P.tiles; ++t) {
    const int ty = ty0 + t / nt, tx = t % nt;
    const float* base = in + I.at(2 * ty - 1, 2 * tx - 1);
    for (int c = 0; c < P.cp; c += L) {
      B d[4][4];
#pragma GCC unroll 4
      for (int i = 0; i < 4; ++i)
#pragma GCC unroll 4
        for (int j = 0; j < 4; ++j) d[i][j] = B::load_aligned(base + i * prow + j * I.cs + c);
      B r[4][4];
#pragma GCC unroll 4
      for (int j = 0; j < 4; ++j) {
        r[0][j] = d[0][j] - d[2][j];
        r[1][j] = d[1][j] + d[2][j];
        r[2][j] = d[2][j] - d[1][j];
        r[3][j] = d[1][j] - d[3][j];
      }
#pragma GCC unroll 4
      for (int i = 0; i < 4; ++i) {
        const B s[4] = {r[i][0] - r[i][2], r[i][1] + r[i][2], r[i][2] - r[i][1], r[i][1] - r[i][3]};
#pragma GCC unroll 4
        for (int j = 0; j < 4; ++j)
          s[j].store_aligned(v + std::size_t(i * 4 + j) * P.vplane + std::size_t(t) * P.cp + c);
      }
    }
  }
}

/// One register tile of the products: PT tiles x V channel vectors of M[e], over every input
/// channel. `v` points at tile t0's row of V[e], `u` at U[e]'s first column k0, `m` at
/// M[e][t0][k0].
template <class B, int Cin, int Cp, int Cs, int PT, int V>
[[gnu::always_inline]] inline void
product_tile(const float* __restrict v, const float* __restrict u, float* __restrict m) noexcept {
  constexpr int L = int(B::size);
  B acc[PT][V];
#pragma GCC unroll 64
  for (int p = 0; p < PT; ++p)
#pragma GCC unroll 16
    for (int q = 0; q < V; ++q) acc[p][q] = B(0.0f);
#pragma GCC unroll 4
  for (int c = 0; c < Cin; ++c) {
    B w[V];
#pragma GCC unroll 16
    for (int q = 0; q < V; ++q) w[q] = B::load_aligned(u + std::size_t(c) * Cs + q * L);
#pragma GCC unroll 64
    for (int p = 0; p < PT; ++p) {
      const B x(v[std::size_t(p) * Cp + c]);
#pragma GCC unroll 16
      for (int q = 0; q < V; ++q) acc[p][q] = xsimd::fma(x, w[q], acc[p][q]);
    }
  }
#pragma GCC unroll 64
  for (int p = 0; p < PT; ++p)
#pragma GCC unroll 16
    for (int q = 0; q < V; ++q) acc[p][q].store_aligned(m + std::size_t(p) * Cs + q * L);
}

/// Tiles [t0, t1) in steps of PT x channel vectors [q0, q0 + V * count), for every e.
template <class B, Layout I, Layout O, Plan P, int PT, int V>
inline void products(const float* v, const float* u, float* m, int t0, int t1, int q0,
                     int count) noexcept {
  constexpr int L = int(B::size);
  for (int e = 0; e < 16; ++e) {
    const float* ve = v + std::size_t(e) * P.vplane;
    const float* ue = u + std::size_t(e) * I.c * O.cs;
    float* me = m + std::size_t(e) * P.mplane;
    for (int b = 0; b < count; ++b) {
      const int k = (q0 + b * V) * L;
      for (int t = t0; t < t1; t += PT)
        product_tile<B, I.c, P.cp, O.cs, PT, V>(ve + std::size_t(t) * P.cp, ue + k,
                                                me + std::size_t(t) * O.cs + k);
    }
  }
}

/// Y = A^T M A (A^T = [[1, 1, 1, 0], [0, 1, -1, -1]]), bias, activation, epilogue, stored.
template <class B, Layout O, Plan P, Act A, bool Epi>
inline void transform_output(const float* __restrict m, const float* __restrict bias,
                             const float* es, const float* et, int ty0,
                             float* __restrict out) noexcept {
  constexpr int L = int(B::size), nt = O.w / 2;
  constexpr std::size_t plane = P.mplane;
  for (int t = 0; t < P.tiles; ++t) {
    const int ty = ty0 + t / nt, tx = t % nt;
    for (int k = 0; k < O.cs; k += L) {
      const float* mp = m + std::size_t(t) * O.cs + k;
      B x[4][4];
#pragma GCC unroll 4
      for (int i = 0; i < 4; ++i)
#pragma GCC unroll 4
        for (int j = 0; j < 4; ++j) x[i][j] = B::load_aligned(mp + (i * 4 + j) * plane);
      B r[2][4];
#pragma GCC unroll 4
      for (int j = 0; j < 4; ++j) {
        r[0][j] = x[0][j] + x[1][j] + x[2][j];
        r[1][j] = x[1][j] - x[2][j] - x[3][j];
      }
      const B b = B::load_aligned(bias + k);
      B s(0.0f), h(0.0f);
      if constexpr (Epi) s = B::load_aligned(es + k), h = B::load_aligned(et + k);
#pragma GCC unroll 2
      for (int i = 0; i < 2; ++i) {
        B y[2] = {r[i][0] + r[i][1] + r[i][2] + b, r[i][1] - r[i][2] - r[i][3] + b};
#pragma GCC unroll 2
        for (int j = 0; j < 2; ++j) {
          if constexpr (A == Act::relu) y[j] = xsimd::max(y[j], B(0.0f));
          if constexpr (Epi) y[j] = xsimd::fma(y[j], s, h);
          y[j].store_aligned(out + O.at(2 * ty + i, 2 * tx + j) + k);
        }
      }
    }
  }
}

/// The layer: `u` from transform_filter, `v` and `m` scratch of plan().vsize and .msize floats.
template <class Backend, Layout I, Layout O, Act A, bool Epi>
void conv3x3(const float* in, const float* u, const float* b, const float* es, const float* et,
             float* v, float* m, float* out) noexcept {
  using B = typename Backend::batch;
  constexpr int L = Backend::lanes;
  constexpr Plan P = plan<I, O, L>();
  constexpr int nvec = O.cs / L;
  constexpr simd::Tile t = simd::choose_tile(1, P.tiles, nvec, Backend::registers);
  constexpr int RT = P.tiles % t.pw, RV = nvec % t.v;
  constexpr int tfull = P.tiles - RT, vfull = nvec / t.v;
  for (int ty0 = 0; ty0 < O.h / 2; ty0 += P.rows) {
    transform_input<B, I, O, P>(in, ty0, v);
    products<B, I, O, P, t.pw, t.v>(v, u, m, 0, tfull, 0, vfull);
    if constexpr (RT > 0) products<B, I, O, P, RT, t.v>(v, u, m, tfull, P.tiles, 0, vfull);
    if constexpr (RV > 0) {
      products<B, I, O, P, t.pw, RV>(v, u, m, 0, tfull, vfull * t.v, 1);
      if constexpr (RT > 0) products<B, I, O, P, RT, RV>(v, u, m, tfull, P.tiles, vfull * t.v, 1);
    }
    transform_output<B, O, P, A, Epi>(m, b, es, et, ty0, out);
  }
}

} // namespace cacc::kernels::winograd
