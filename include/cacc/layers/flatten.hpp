#pragma once
/// \file
/// Flatten in Keras (channels-last) order. Free when its input has no channel padding.
#include "cacc/core/layer.hpp"
#include "cacc/core/weights.hpp"

#include <algorithm>
#include <string>

namespace cacc {

struct Flatten {
  static constexpr std::string_view kind = "flatten";
  static constexpr LayerInfo info{Op::flatten, Act::linear, 0};
  static constexpr DynShape out(DynShape in) { return {1, 1, int(in.size())}; }
  static constexpr double flops(DynShape) { return 0; }
  template <int I, class In>
  static constexpr bool check() {
    return true;
  }
  static std::string canonical() { return "flatten"; }
  static std::vector<ParamSpec> params(DynShape) { return {}; }

  template <class Ctx>
  struct stage {
    static constexpr Layout I = Ctx::in, O = Ctx::out;
    alignas(64) float out[O.elems()]{};
    void prepare(const Weights&) {}
    void run(const float* in) noexcept {
      for (int y = 0; y < I.h; ++y)
        for (int x = 0; x < I.w; ++x)
          std::copy_n(in + I.at(y, x), I.c, out + (std::size_t(y) * I.w + x) * I.c);
    }
  };
};

} // namespace cacc
