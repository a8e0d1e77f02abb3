#pragma once
/// \file
/// Dense layer with xsimd: output units in vectors, one broadcast per input, several partial
/// sums per vector when there are few vectors, so the FMA latency is hidden.
#include "cacc/core/activation.hpp"

#include <xsimd/xsimd.hpp>

#include <cstddef>

namespace cacc::kernels::simd {

template <class B, int N, int Ocs, int V0, int V, Act A, bool Epi>
[[gnu::always_inline]] inline void dense_block(const float* __restrict x, const float* __restrict w,
                                               const float* bias, const float* es, const float* et,
                                               float* __restrict y) noexcept {
  constexpr int L = int(B::size);
  constexpr int S = V >= 8 ? 1 : (8 + V - 1) / V; // independent partial sums per vector
  B acc[S][V];
#pragma GCC unroll 16
  for (int s = 0; s < S; ++s)
#pragma GCC unroll 16
    for (int v = 0; v < V; ++v) acc[s][v] = B(0.0f);
  int i = 0;
  for (; i + S <= N; i += S) {
#pragma GCC unroll 16
    for (int s = 0; s < S; ++s) {
      const B xb(x[i + s]);
      const float* wp = w + std::size_t(i + s) * Ocs + V0 * L;
#pragma GCC unroll 16
      for (int v = 0; v < V; ++v)
        acc[s][v] = xsimd::fma(xb, B::load_aligned(wp + v * L), acc[s][v]);
    }
  }
  for (; i < N; ++i) {
    const B xb(x[i]);
    const float* wp = w + std::size_t(i) * Ocs + V0 * L;
#pragma GCC unroll 16
    for (int v = 0; v < V; ++v) acc[0][v] = xsimd::fma(xb, B::load_aligned(wp + v * L), acc[0][v]);
  }
#pragma GCC unroll 16
  for (int v = 0; v < V; ++v) {
    B r = B::load_aligned(bias + (V0 + v) * L);
#pragma GCC unroll 16
    for (int s = 0; s < S; ++s) r += acc[s][v];
    if constexpr (A == Act::relu) r = xsimd::max(r, B(0.0f));
    if constexpr (Epi)
      r = xsimd::fma(r, B::load_aligned(es + (V0 + v) * L), B::load_aligned(et + (V0 + v) * L));
    r.store_aligned(y + (V0 + v) * L);
  }
}

template <class B, int N, int Ocs, int V0, Act A, bool Epi>
inline void dense_from(const float* x, const float* w, const float* b, const float* es,
                       const float* et, float* y) noexcept {
  constexpr int nvec = Ocs / int(B::size);
  if constexpr (V0 < nvec) {
    constexpr int V = nvec - V0 < 8 ? nvec - V0 : 8;
    dense_block<B, N, Ocs, V0, V, A, Epi>(x, w, b, es, et, y);
    dense_from<B, N, Ocs, V0 + V, A, Epi>(x, w, b, es, et, y);
  }
}

template <class Backend, int N, int Ocs, Act A, bool Epi>
void dense(const float* x, const float* w, const float* b, const float* es, const float* et,
           float* y) noexcept {
  static_assert(Ocs % Backend::lanes == 0, "dense_simd: output stride must be a multiple of lanes");
  dense_from<typename Backend::batch, N, Ocs, 0, A, Epi>(x, w, b, es, et, y);
}

} // namespace cacc::kernels::simd
