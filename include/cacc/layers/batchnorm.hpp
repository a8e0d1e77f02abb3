#pragma once
/// \file
/// BatchNorm (Keras BatchNormalization over the channel axis; inference uses the moving
/// statistics). Usually absorbed by the plan; it runs on its own only where nothing can take it.
#include "cacc/core/stage.hpp"
#include "cacc/kernels/pointwise.hpp"
#include "cacc/layers/detail/fold.hpp"

#include <string>

namespace cacc {

struct BatchNorm {
  static constexpr std::string_view kind = "batchnorm";
  static constexpr LayerInfo info = LayerInfo::absorbable(LayerInfo::Absorbed::batchnorm, true);
  static constexpr DynShape out(DynShape in) { return in; }
  static constexpr double flops(DynShape) { return 0; }
  template <int I, class In>
  static constexpr bool check() {
    return true;
  }
  static std::string canonical() { return "batchnorm"; }
  static std::vector<ParamSpec> params(DynShape in) {
    const std::size_t c = std::size_t(in.c);
    return {{"gamma", {c}}, {"beta", {c}}, {"moving_mean", {c}}, {"moving_variance", {c}}};
  }

  template <class Ctx>
  struct stage : StageBase<Ctx> {
    using StageBase<Ctx>::I, StageBase<Ctx>::O, StageBase<Ctx>::out;
    alignas(64) float s[I.cs]{};
    alignas(64) float t[I.cs]{};
    void prepare(const Weights& wt) {
      detail::pack_affine(detail::bn_affine(wt.layers[Ctx::index]), s, t);
    }
    void run(const float* in) noexcept {
      kernels::pointwise<typename Ctx::backend, I, O, false, true>(in, s, t, out);
    }
  };
};

} // namespace cacc
