#pragma once
/// \file
/// Reference 2-D convolution (stride 1, 'same' padding): plain loops, any channel stride.
#include "cacc/core/activation.hpp"
#include "cacc/core/layout.hpp"

#include <algorithm>

namespace cacc::kernels::scalar {

/// w is [KH][KW][I.c][O.cs] (Keras kernel order, output channels padded to O.cs); the input's halo
/// (I.pad >= KH / 2, KW / 2) supplies the zero padding. KH = 1 is a 1-D convolution along a row.
template <Layout I, Layout O, int KH, int KW, Act A, bool Epi>
void conv2d(const float* in, const float* w, const float* bias, const float* es, const float* et,
            float* out) noexcept {
  static_assert(I.pad >= KH / 2 && I.pad >= KW / 2, "conv2d input needs a halo of K / 2");
  for (int y = 0; y < O.h; ++y)
    for (int x = 0; x < O.w; ++x)
      for (int co = 0; co < O.cs; ++co) {
        float acc = bias[co];
        for (int kh = 0; kh < KH; ++kh)
          for (int kw = 0; kw < KW; ++kw) {
            const float* ip = in + I.at(y + kh - KH / 2, x + kw - KW / 2);
            const float* wp = w + std::size_t(kh * KW + kw) * I.c * O.cs + co;
            for (int ci = 0; ci < I.c; ++ci) acc += ip[ci] * wp[std::size_t(ci) * O.cs];
          }
        if constexpr (A == Act::relu) acc = std::max(acc, 0.0f);
        if constexpr (Epi) acc = acc * es[co] + et[co];
        out[O.at(y, x) + co] = acc;
      }
}

} // namespace cacc::kernels::scalar
