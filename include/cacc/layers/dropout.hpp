#pragma once
/// \file
/// Dropout<rate>: identity at inference (the plan never gives it a stage); training uses the rate.
#include "cacc/core/layer.hpp"

#include <charconv>
#include <string>

namespace cacc {

template <float Rate>
struct Dropout {
  static_assert(Rate >= 0.0f && Rate < 1.0f, "cacc: Dropout rate must be in [0, 1)");
  static constexpr float rate = Rate;
  static constexpr std::string_view kind = "dropout";
  static constexpr LayerInfo info{Op::dropout, Act::linear, 0};
  static constexpr DynShape out(DynShape in) { return in; }
  static constexpr double flops(DynShape) { return 0; }
  template <int I, class In>
  static constexpr bool check() {
    return true;
  }
  static std::string canonical() {
    char buf[32];
    auto r = std::to_chars(buf, buf + sizeof buf, Rate);
    return "dropout(" + std::string(buf, r.ptr) + ")";
  }
  static std::vector<ParamSpec> params(DynShape) { return {}; }
  template <class Ctx>
  struct stage; // always an alias at inference
};

} // namespace cacc
