#pragma once
/// \file
/// Max pooling and per-channel affine / ReLU over a Layout, vectorised over channels when the
/// channel stride allows it (scalar otherwise: same code, one lane).
#include "cacc/core/layout.hpp"

#include <xsimd/xsimd.hpp>

#include <algorithm>
#include <cstddef>

namespace cacc::kernels {

namespace detail {
template <class Backend, Layout I>
constexpr bool vectorisable() {
  return Backend::lanes > 1 && I.cs % Backend::lanes == 0;
}
} // namespace detail

/// 'valid' max pooling with a PH x PW window and stride (PH, PW) (Keras MaxPooling2D defaults;
/// PH = 1 is MaxPooling1D along a row).
template <class Backend, Layout I, Layout O, int PH, int PW>
void maxpool2d(const float* in, float* out) noexcept {
  static_assert(I.cs == O.cs, "maxpool keeps the channel stride");
  for (int y = 0; y < O.h; ++y)
    for (int x = 0; x < O.w; ++x) {
      float* op = out + O.at(y, x);
      if constexpr (detail::vectorisable<Backend, I>()) {
        using B = typename Backend::batch;
        constexpr int L = Backend::lanes;
        for (int c = 0; c < I.cs; c += L) {
          B m = B::load_aligned(in + I.at(y * PH, x * PW) + c);
          for (int dy = 0; dy < PH; ++dy)
            for (int dx = 0; dx < PW; ++dx)
              m = xsimd::max(m, B::load_aligned(in + I.at(y * PH + dy, x * PW + dx) + c));
          m.store_aligned(op + c);
        }
      } else {
        for (int c = 0; c < I.c; ++c) {
          float m = in[I.at(y * PH, x * PW) + c];
          for (int dy = 0; dy < PH; ++dy)
            for (int dx = 0; dx < PW; ++dx) m = std::max(m, in[I.at(y * PH + dy, x * PW + dx) + c]);
          op[c] = m;
        }
      }
    }
}

/// y = max(x, 0) (Relu) and / or y = x * s + t (Affine), per channel, interior pixels only.
template <class Backend, Layout I, Layout O, bool Relu, bool Affine>
void pointwise(const float* in, const float* s, const float* t, float* out) noexcept {
  static_assert(I.cs == O.cs && I.h == O.h && I.w == O.w, "pointwise keeps the layout");
  for (int y = 0; y < O.h; ++y)
    for (int x = 0; x < O.w; ++x) {
      const float* ip = in + I.at(y, x);
      float* op = out + O.at(y, x);
      if constexpr (detail::vectorisable<Backend, I>()) {
        using B = typename Backend::batch;
        for (int c = 0; c < I.cs; c += Backend::lanes) {
          B v = B::load_aligned(ip + c);
          if constexpr (Relu) v = xsimd::max(v, B(0.0f));
          if constexpr (Affine) v = xsimd::fma(v, B::load_aligned(s + c), B::load_aligned(t + c));
          v.store_aligned(op + c);
        }
      } else {
        for (int c = 0; c < I.c; ++c) {
          float v = ip[c];
          if constexpr (Relu) v = std::max(v, 0.0f);
          if constexpr (Affine) v = v * s[c] + t[c];
          op[c] = v;
        }
      }
    }
}

} // namespace cacc::kernels
