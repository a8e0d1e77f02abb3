#pragma once
/// \file
/// Building blocks that layer definitions share.
#include "cacc/core/layer.hpp"
#include "cacc/core/layout.hpp"
#include "cacc/core/weights.hpp"

#include <vector>

namespace cacc {

/// Defaults of a layer without parameters: no FLOPs counted, any input accepted.
struct ParameterFree {
  static constexpr double flops(DynShape) { return 0; }
  template <int I, class In>
  static constexpr bool check() {
    return true;
  }
  static std::vector<ParamSpec> params(DynShape) { return {}; }
};

/// ... that also keeps its input's shape.
struct ShapePreserving : ParameterFree {
  static constexpr DynShape out(DynShape in) { return in; }
};

/// What every inference stage has: the layouts it reads and writes and its output buffer (whose
/// halo stays zero). Stages without parameters need no preparation.
template <class Ctx>
struct StageBase {
  static constexpr Layout I = Ctx::in, O = Ctx::out;
  alignas(64) float out[O.elems()]{};
  void prepare(const Weights&) {}
};

} // namespace cacc
