#pragma once
/// \file
/// Reference dense layer: y[o] = act(b[o] + sum_i x[i] w[i][o]) (* s + t).
#include "cacc/core/activation.hpp"

#include <algorithm>
#include <cstddef>

namespace cacc::kernels::scalar {

/// w is [N][Ocs] (Keras [in][out], outputs padded to Ocs).
template <int N, int Ocs, Act A, bool Epi>
void dense(const float* x, const float* w, const float* bias, const float* es, const float* et,
           float* y) noexcept {
  for (int o = 0; o < Ocs; ++o) {
    float acc = bias[o];
    for (int i = 0; i < N; ++i) acc += x[i] * w[std::size_t(i) * Ocs + o];
    if constexpr (A == Act::relu) acc = std::max(acc, 0.0f);
    if constexpr (Epi) acc = acc * es[o] + et[o];
    y[o] = acc;
  }
}

} // namespace cacc::kernels::scalar
