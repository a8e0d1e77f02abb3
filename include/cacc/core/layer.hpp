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

/// Operations the planner knows how to fuse; anything else is `op::other` and runs on its own.
enum class Op { conv2d, dense, batchnorm, relu, maxpool2d, dropout, flatten, softmax, other };

struct LayerInfo {
  Op op = Op::other;
  Act act = Act::linear; ///< activation fused into the layer itself (conv2d, dense)
  int kernel = 0;        ///< conv kernel size (halo the layer needs on its input = kernel / 2)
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
