#pragma once
/// \file
/// Softmax over a flat vector (the classifier head).
#include "cacc/core/layer.hpp"
#include "cacc/core/weights.hpp"

#include <algorithm>
#include <cmath>
#include <string>

namespace cacc {

struct Softmax {
  static constexpr std::string_view kind = "softmax";
  static constexpr LayerInfo info{Op::softmax, Act::linear, 0};
  static constexpr DynShape out(DynShape in) { return in; }
  static constexpr double flops(DynShape) { return 0; }
  template <int I, class In>
  static constexpr bool check() {
    static_assert(In::flat, "cacc: Softmax needs a flat input (H = W = 1): put Flatten and a "
                            "Dense before it");
    return true;
  }
  static std::string canonical() { return "softmax"; }
  static std::vector<ParamSpec> params(DynShape) { return {}; }

  template <class Ctx>
  struct stage {
    static constexpr Layout I = Ctx::in, O = Ctx::out;
    alignas(64) float out[O.elems()]{};
    void prepare(const Weights&) {}
    void run(const float* in) noexcept {
      const float m = *std::max_element(in, in + I.c);
      float sum = 0;
      for (int c = 0; c < I.c; ++c) sum += (out[c] = std::exp(in[c] - m));
      for (int c = 0; c < I.c; ++c) out[c] /= sum;
    }
  };
};

} // namespace cacc
