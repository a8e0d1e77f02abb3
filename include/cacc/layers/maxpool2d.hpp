#pragma once
/// \file
/// Max pooling, stride = window, 'valid' (odd sizes round down, as in Keras):
///  - MaxPool2D<P>: P x P windows;
///  - MaxPool1D<P>: windows of P bins along the width of a 1 x W x C profile.
#include "cacc/core/stage.hpp"
#include "cacc/kernels/pointwise.hpp"

#include <string>

namespace cacc {

namespace detail {

template <int PH, int PW>
struct PoolCore : ParameterFree {
  static_assert(PH >= 1 && PW >= 1, "cacc: a pooling window must be positive");
  static constexpr LayerInfo info = LayerInfo::channelwise();
  static constexpr DynShape out(DynShape in) {
    return {in.h / PH > 0 ? in.h / PH : 1, in.w / PW > 0 ? in.w / PW : 1, in.c};
  }

  template <class Ctx>
  struct stage : StageBase<Ctx> {
    using StageBase<Ctx>::I, StageBase<Ctx>::O, StageBase<Ctx>::out;
    void run(const float* in) noexcept {
      kernels::maxpool2d<typename Ctx::backend, I, O, PH, PW>(in, out);
    }
  };
};

} // namespace detail

template <int P = 2>
struct MaxPool2D : detail::PoolCore<P, P> {
  static constexpr std::string_view kind = "maxpool2d";
  template <int I, class In>
  static constexpr bool check() {
    static_assert(In::h >= P && In::w >= P,
                  "cacc: MaxPool2D window is larger than its input (I and In in the "
                  "instantiation note are the layer index and its input shape)");
    return true;
  }
  static std::string canonical() { return "maxpool2d(" + std::to_string(P) + ")"; }
};

template <int P = 2>
struct MaxPool1D : detail::PoolCore<1, P> {
  static constexpr std::string_view kind = "maxpool1d";
  template <int I, class In>
  static constexpr bool check() {
    static_assert(In::h == 1 && In::w >= P,
                  "cacc: MaxPool1D needs a 1 x W x C input with W >= its window (I and In in the "
                  "instantiation note are the layer index and its input shape)");
    return true;
  }
  static std::string canonical() { return "maxpool1d(" + std::to_string(P) + ")"; }
};

} // namespace cacc
