#pragma once
/// \file
/// BatchNorm as a per-channel affine map y = x * s + t, and its folds into linear layers.
#include "cacc/core/weights.hpp"

#include <cmath>
#include <cstddef>
#include <vector>

namespace cacc::detail {

struct Affine {
  std::vector<double> s, t;
};

/// Keras BatchNormalization at inference: s = gamma / sqrt(var + eps), t = beta - mean * s.
inline Affine bn_affine(const LayerWeights& bn) {
  const auto& g = bn.arrays[0];
  const auto& b = bn.arrays[1];
  const auto& m = bn.arrays[2];
  const auto& v = bn.arrays[3];
  Affine a{std::vector<double>(g.size()), std::vector<double>(g.size())};
  for (std::size_t c = 0; c < g.size(); ++c) {
    a.s[c] = double(g[c]) / std::sqrt(double(v[c]) + double(bn.epsilon));
    a.t[c] = double(b[c]) - double(m[c]) * a.s[c];
  }
  return a;
}

/// Packs a Keras kernel [rows][cout] into [rows][cs] (cs >= cout, zero padded), folding an
/// output-side affine (BatchNorm right after the layer) and an input-side affine (BatchNorm on a
/// dense layer's input, row r scaled by in.s[r / rows_per_in]) into kernel and bias. `fold_in` and
/// `fold_out` may be null.
inline void pack_linear(const std::vector<float>& kernel, const std::vector<float>& bias,
                        std::size_t rows, std::size_t cout, std::size_t cs, const Affine* fold_in,
                        const Affine* fold_out, float* w, float* b) {
  std::vector<double> bb(bias.begin(), bias.end());
  if (fold_in)
    for (std::size_t r = 0; r < rows; ++r)
      for (std::size_t o = 0; o < cout; ++o) bb[o] += fold_in->t[r] * kernel[r * cout + o];
  for (std::size_t r = 0; r < rows; ++r)
    for (std::size_t o = 0; o < cout; ++o) {
      double k = kernel[r * cout + o];
      if (fold_in) k *= fold_in->s[r];
      if (fold_out) k *= fold_out->s[o];
      w[r * cs + o] = float(k);
    }
  for (std::size_t o = 0; o < cout; ++o)
    b[o] = float(fold_out ? bb[o] * fold_out->s[o] + fold_out->t[o] : bb[o]);
}

/// The epilogue affine of a fused BatchNorm, padded to cs with zeros.
inline void pack_affine(const Affine& a, float* s, float* t) {
  for (std::size_t c = 0; c < a.s.size(); ++c) s[c] = float(a.s[c]), t[c] = float(a.t[c]);
}

} // namespace cacc::detail
