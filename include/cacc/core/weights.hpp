#pragma once
/// \file
/// The trainable parameters of a network in Keras layout, as stored in a model file.
#include "cacc/core/error.hpp"
#include "cacc/core/random.hpp"
#include "cacc/core/topology.hpp"

#include <cmath>
#include <cstddef>
#include <string>
#include <vector>

namespace cacc {

struct LayerWeights {
  std::vector<std::vector<float>> arrays; ///< one per ParamSpec of the layer, same order
  double epsilon = 1e-3;                  ///< batchnorm only
};

/// All parameters of a network, one entry per layer (parameterless layers hold nothing).
struct Weights {
  std::vector<LayerWeights> layers;

  /// Zero-filled weights of the right sizes for a topology (BatchNorm: gamma = variance = 1).
  static Weights zeros(const Topology& t) {
    Weights w;
    w.layers.resize(t.layers.size());
    for (std::size_t i = 0; i < t.layers.size(); ++i) {
      for (const auto& p : t.layers[i].params) {
        float fill = (p.name == "gamma" || p.name == "moving_variance") ? 1.0f : 0.0f;
        w.layers[i].arrays.emplace_back(p.count(), fill);
      }
    }
    return w;
  }

  /// Random weights of a realistic scale for a topology, for timing and plumbing (benchmarks,
  /// tests of code around a network), not a model: He-uniform kernels, biases and BatchNorm
  /// shifts and means in +-0.1, gammas and variances in [0.5, 1.5].
  static Weights random(const Topology& t, std::uint64_t seed) {
    Weights w = zeros(t);
    Rng r(seed);
    for (std::size_t i = 0; i < t.layers.size(); ++i)
      for (std::size_t k = 0; k < t.layers[i].params.size(); ++k) {
        const auto& spec = t.layers[i].params[k];
        const double limit =
            spec.name == "kernel" ? std::sqrt(6.0 / double(spec.count() / spec.dims.back())) : 0.1;
        const bool scale = spec.name == "gamma" || spec.name == "moving_variance";
        for (auto& v : w.layers[i].arrays[k])
          v = float(scale ? r.uniform(0.5, 1.5) : r.uniform(-limit, limit));
      }
    return w;
  }

  /// Throws cacc::Error naming the layer and array when sizes differ from the topology or a value
  /// is not finite.
  void check(const Topology& t) const {
    if (layers.size() != t.layers.size())
      throw Error("weights have " + std::to_string(layers.size()) + " layers, topology has " +
                  std::to_string(t.layers.size()));
    for (std::size_t i = 0; i < t.layers.size(); ++i) {
      const auto& specs = t.layers[i].params;
      const auto& arrs = layers[i].arrays;
      if (arrs.size() != specs.size())
        throw Error("layer " + t.group_name(i) + ": expected " + std::to_string(specs.size()) +
                    " arrays, found " + std::to_string(arrs.size()));
      for (std::size_t k = 0; k < specs.size(); ++k) {
        if (arrs[k].size() != specs[k].count())
          throw Error("layer " + t.group_name(i) + " " + specs[k].name + ": expected " +
                      std::to_string(specs[k].count()) + " values, found " +
                      std::to_string(arrs[k].size()));
        for (float v : arrs[k])
          if (!std::isfinite(v))
            throw Error("layer " + t.group_name(i) + " " + specs[k].name +
                        " contains a non-finite value");
      }
      if (t.layers[i].kind == "batchnorm") {
        if (!(layers[i].epsilon > 0.0f))
          throw Error("layer " + t.group_name(i) + ": epsilon must be positive");
        // A negative variance makes every output NaN (the square root of a negative number).
        for (std::size_t k = 0; k < specs.size(); ++k)
          if (specs[k].name == "moving_variance")
            for (float v : arrs[k])
              if (v < 0)
                throw Error("layer " + t.group_name(i) +
                            " moving_variance holds a negative value (" + std::to_string(v) +
                            "): a variance is never negative");
      }
    }
  }
};

} // namespace cacc
