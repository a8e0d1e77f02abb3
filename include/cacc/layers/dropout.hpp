#pragma once
/// \file
/// Dropout<rate>: identity at inference (the plan never gives it a stage); training uses the rate.
#include "cacc/core/stage.hpp"

#include <charconv>
#include <string>

namespace cacc {

template <float Rate>
struct Dropout : ShapePreserving {
  static_assert(Rate >= 0.0f && Rate < 1.0f, "cacc: Dropout rate must be in [0, 1)");
  static constexpr float rate = Rate;
  static constexpr std::string_view kind = "dropout";
  static constexpr LayerInfo info = LayerInfo::absorbable(LayerInfo::Absorbed::identity);
  static std::string canonical() {
    char buf[32];
    auto r = std::to_chars(buf, buf + sizeof buf, Rate);
    return "dropout(" + std::string(buf, r.ptr) + ")";
  }
  template <class Ctx>
  struct stage; // always an alias at inference
};

} // namespace cacc
