#pragma once
/// \file
/// ReLU. Fused into the conv or dense layer before it where possible.
#include "cacc/core/stage.hpp"
#include "cacc/kernels/pointwise.hpp"

#include <string>

namespace cacc {

struct ReLU : ShapePreserving {
  static constexpr std::string_view kind = "relu";
  static constexpr LayerInfo info = LayerInfo::absorbable(LayerInfo::Absorbed::relu, true);
  static std::string canonical() { return "relu"; }

  template <class Ctx>
  struct stage : StageBase<Ctx> {
    using StageBase<Ctx>::I, StageBase<Ctx>::O, StageBase<Ctx>::out;
    void run(const float* in) noexcept {
      kernels::pointwise<typename Ctx::backend, I, O, true, false>(in, nullptr, nullptr, out);
    }
  };
};

} // namespace cacc
