#pragma once
/// \file
/// ReLU. Fused into the conv or dense layer before it where possible.
#include "cacc/core/layer.hpp"
#include "cacc/core/weights.hpp"
#include "cacc/kernels/pointwise.hpp"

#include <string>

namespace cacc {

struct ReLU {
  static constexpr std::string_view kind = "relu";
  static constexpr LayerInfo info{Op::relu, Act::linear, 0};
  static constexpr DynShape out(DynShape in) { return in; }
  static constexpr double flops(DynShape) { return 0; }
  template <int I, class In>
  static constexpr bool check() {
    return true;
  }
  static std::string canonical() { return "relu"; }
  static std::vector<ParamSpec> params(DynShape) { return {}; }

  template <class Ctx>
  struct stage {
    static constexpr Layout I = Ctx::in, O = Ctx::out;
    alignas(64) float out[O.elems()]{};
    void prepare(const Weights&) {}
    void run(const float* in) noexcept {
      kernels::pointwise<typename Ctx::backend, I, O, true, false>(in, nullptr, nullptr, out);
    }
  };
};

} // namespace cacc
