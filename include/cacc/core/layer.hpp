#pragma once
/// \file
/// The layer interface, written down once (docs/layer-interface.md explains it with an example).
///
/// A layer is a type L with
///  - `static constexpr std::string_view kind` its group suffix in model files ("conv2d");
///  - `static constexpr LayerInfo info`      what the planner needs (op, sizes, fused activation);
///  - `static constexpr DynShape out(DynShape)` its output shape;
///  - `template <int I, class In> static constexpr bool check()` static_asserts on its input shape
///    (I is its index in the layer list, so a failing assertion's instantiation names both);
///  - `static constexpr double flops(DynShape in)` multiply-adds x 2 (0 for cheap layers);
///  - `static std::string canonical()`        its piece of the topology string;
///  - `static std::vector<ParamSpec> params(DynShape in)` its arrays in Keras layout;
///  - `template <class Ctx> struct stage`     the inference code (see network.hpp for Ctx).
#include "cacc/core/activation.hpp"
#include "cacc/core/shape.hpp"
#include "cacc/core/topology.hpp"

#include <concepts>
#include <string>
#include <string_view>
#include <vector>

namespace cacc {

/// What a layer tells the planner (core/plan.hpp) about itself, so that the planner fuses it with
/// its neighbours without knowing it: a new layer declares its own, and the default (nothing)
/// runs it as a stage of its own (docs/layer-interface.md).
struct LayerInfo {
  /// What the planner can absorb into a neighbouring linear stage: a per-channel affine map
  /// (BatchNorm), an elementwise ReLU, the identity (Dropout at inference), a reshape to one flat
  /// vector (free when the channels carry no padding).
  enum class Absorbed { no, batchnorm, relu, identity, flatten };

  /// A linear map with a bias (convolution, dense): its stage's epilogue applies an activation
  /// and a BatchNorm after it, and a BatchNorm right after it folds into its weights.
  bool linear = false;
  Act act = Act::linear; ///< the activation a linear layer applies itself
  int kernel = 0;        ///< a convolution reads kernel / 2 around each output: its input's halo
  /// A linear layer that also folds a BatchNorm right before it into its weights (dense, whose
  /// input is one vector).
  bool folds_batchnorm_before = false;
  Absorbed absorbed = Absorbed::no;
  /// Works channel by channel and keeps its input's channel stride (pooling, BatchNorm, ReLU).
  bool keeps_channel_stride = false;
  /// A softmax: the last layer training needs (categorical cross-entropy).
  bool softmax = false;

  /// A linear layer: its activation, its kernel (0: dense), whether it folds a BatchNorm before it.
  static constexpr LayerInfo linear_map(Act a, int kernel = 0, bool folds_before = false) {
    LayerInfo i;
    i.linear = true, i.act = a, i.kernel = kernel, i.folds_batchnorm_before = folds_before;
    return i;
  }
  /// A layer the planner may absorb into a linear neighbour.
  static constexpr LayerInfo absorbable(Absorbed what, bool keeps_stride = false) {
    LayerInfo i;
    i.absorbed = what, i.keeps_channel_stride = keeps_stride;
    return i;
  }
  /// A stage of its own that keeps its input's channel stride (pooling).
  static constexpr LayerInfo channelwise() {
    LayerInfo i;
    i.keeps_channel_stride = true;
    return i;
  }
  static constexpr LayerInfo softmax_output() {
    LayerInfo i;
    i.softmax = true;
    return i;
  }
};

template <class L>
concept Layer = requires(DynShape s) {
  { L::kind } -> std::convertible_to<std::string_view>;
  { L::info } -> std::convertible_to<LayerInfo>;
  { L::flops(s) } -> std::convertible_to<double>;
  { L::out(s) } -> std::same_as<DynShape>;
  { L::canonical() } -> std::convertible_to<std::string>;
  { L::params(s) } -> std::same_as<std::vector<ParamSpec>>;
};

/// What a conv2d/dense stage absorbs from the layers after (or, for bn_in, before) it.
struct Fusion {
  Act act = Act::linear; ///< activation applied to acc + bias
  int bn_fold = -1;      ///< BatchNorm right after the linear op: folded into kernel and bias
  int bn_epi = -1;       ///< BatchNorm after the activation: y = act(.) * s + t in the epilogue
  int bn_in = -1;        ///< BatchNorm on a dense layer's input: folded into kernel and bias
  constexpr bool operator==(const Fusion&) const = default;
};

/// The network's input: not a layer, the first element of a Sequential's type list.
template <int H, int W, int C>
struct Input {
  using shape = Shape<H, W, C>;
};

} // namespace cacc
