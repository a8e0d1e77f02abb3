#pragma once
/// \file
/// Run-time description of a compiled network: what the model file must contain.
/// Built once from a Sequential type (see sequential.hpp); file formats and error messages use it,
/// so they need no templates of their own.
#include "cacc/core/shape.hpp"

#include <cstddef>
#include <string>
#include <vector>

namespace cacc {

/// One trainable array of a layer, with its Keras-layout dimensions.
struct ParamSpec {
  std::string name;
  std::vector<std::size_t> dims;
  std::size_t count() const {
    std::size_t n = 1;
    for (auto d : dims) n *= d;
    return n;
  }
};

struct LayerDesc {
  std::string kind;       ///< "conv2d", "dense", "batchnorm", ...
  std::string canonical;  ///< e.g. "conv2d(32,5,relu)"; the piece of the topology string
  std::string activation; ///< fused activation of conv/dense ("linear" or "relu"), else empty
  DynShape in, out;
  std::vector<ParamSpec> params;
};

struct Topology {
  DynShape input;
  std::vector<LayerDesc> layers;

  /// The canonical string stored in model files: "input(32,32,3);conv2d(32,5,linear);relu;...".
  std::string str() const {
    std::string s = "input(" + std::to_string(input.h) + "," + std::to_string(input.w) + "," +
                    std::to_string(input.c) + ")";
    for (const auto& l : layers) s += ";" + l.canonical;
    return s;
  }
  DynShape output() const { return layers.empty() ? input : layers.back().out; }
  /// Numbers in all parameter arrays (BatchNorm's moving statistics included, as Keras counts).
  std::size_t parameters() const {
    std::size_t n = 0;
    for (const auto& l : layers)
      for (const auto& p : l.params) n += p.count();
    return n;
  }

  /// "03_batchnorm": the group name of layer i in a model file.
  std::string group_name(std::size_t i) const {
    std::string n = std::to_string(i);
    if (n.size() < 2) n = "0" + n;
    return n + "_" + layers[i].kind;
  }
};

} // namespace cacc
