#pragma once
/// \file
/// Flatten in Keras (channels-last) order. Free when its input has no channel padding.
#include "cacc/core/stage.hpp"

#include <algorithm>
#include <string>

namespace cacc {

struct Flatten : ParameterFree {
  static constexpr std::string_view kind = "flatten";
  static constexpr LayerInfo info = LayerInfo::absorbable(LayerInfo::Absorbed::flatten);
  static constexpr DynShape out(DynShape in) { return {1, 1, int(in.size())}; }
  static std::string canonical() { return "flatten"; }

  template <class Ctx>
  struct stage : StageBase<Ctx> {
    using StageBase<Ctx>::I, StageBase<Ctx>::O, StageBase<Ctx>::out;
    void run(const float* in) noexcept {
      for (int y = 0; y < I.h; ++y)
        for (int x = 0; x < I.w; ++x)
          std::copy_n(in + I.at(y, x), I.c, out + (std::size_t(y) * I.w + x) * I.c);
    }
  };
};

} // namespace cacc
