#pragma once
/// \file
/// MaxPool2D<P>: P x P window, stride P, 'valid' (odd sizes round down, as in Keras).
#include "cacc/core/stage.hpp"
#include "cacc/kernels/pointwise.hpp"

#include <string>

namespace cacc {

template <int P = 2>
struct MaxPool2D : ParameterFree {
  static_assert(P >= 1, "cacc: MaxPool2D window must be positive");
  static constexpr std::string_view kind = "maxpool2d";
  static constexpr LayerInfo info{Op::maxpool2d, Act::linear, 0};
  static constexpr DynShape out(DynShape in) {
    return {in.h / P > 0 ? in.h / P : 1, in.w / P > 0 ? in.w / P : 1, in.c};
  }
  template <int I, class In>
  static constexpr bool check() {
    static_assert(In::h >= P && In::w >= P,
                  "cacc: MaxPool2D window is larger than its input (I and In in the "
                  "instantiation note are the layer index and its input shape)");
    return true;
  }
  static std::string canonical() { return "maxpool2d(" + std::to_string(P) + ")"; }

  template <class Ctx>
  struct stage : StageBase<Ctx> {
    using StageBase<Ctx>::I, StageBase<Ctx>::O, StageBase<Ctx>::out;
    void run(const float* in) noexcept {
      kernels::maxpool2d<typename Ctx::backend, I, O, P>(in, out);
    }
  };
};

} // namespace cacc
