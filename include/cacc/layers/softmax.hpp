#pragma once
/// \file
/// Softmax over a flat vector (the classifier head).
#include "cacc/core/stage.hpp"

#include <algorithm>
#include <cmath>
#include <string>

namespace cacc {

struct Softmax : ShapePreserving {
  static constexpr std::string_view kind = "softmax";
  static constexpr LayerInfo info = LayerInfo::softmax_output();
  template <int I, class In>
  static constexpr bool check() {
    static_assert(In::flat, "cacc: Softmax needs a flat input (H = W = 1): put Flatten and a "
                            "Dense before it");
    return true;
  }
  static std::string canonical() { return "softmax"; }

  template <class Ctx>
  struct stage : StageBase<Ctx> {
    using StageBase<Ctx>::I, StageBase<Ctx>::O, StageBase<Ctx>::out;
    void run(const float* in) noexcept {
      const float m = *std::max_element(in, in + I.c);
      float sum = 0;
      for (int c = 0; c < I.c; ++c) sum += (out[c] = std::exp(in[c] - m));
      for (int c = 0; c < I.c; ++c) out[c] /= sum;
    }
  };
};

} // namespace cacc
