#pragma once
/// \file
/// What a training run of a network holds at its peak, from its Topology alone (before it runs):
/// the trainer's buffers (activations, the masks and indices of BatchNorm, pooling and Dropout, two
/// gradient buffers), the per-thread buffers of the convolutions' backward, the parameters with
/// their gradients, Adam's moments (double) and the best and averaged weights, and the training
/// data. The process's own libraries are not counted. tests/test_train.cpp checks it against what
/// the allocator hands out.
#include "cacc/core/machine.hpp"
#include "cacc/core/topology.hpp"

#include <xsimd/xsimd.hpp>

#include <algorithm>
#include <cstddef>
#include <cstdio>
#include <optional>
#include <string>

namespace cacc::train {

struct MemoryEstimate {
  std::size_t per_sample = 0; ///< bytes per sample of a batch (training forward and backward)
  std::size_t per_thread = 0; ///< bytes per training thread
  std::size_t fixed = 0;      ///< parameters, gradients, optimiser state, kept weights
  std::size_t input = 0;      ///< bytes of one input sample

  /// Bytes at the peak of training with this batch and thread count on `samples` samples (the
  /// data counted twice: the dataset and its training/validation split).
  std::size_t bytes(int batch, int threads, std::size_t samples) const {
    return per_sample * std::size_t(std::max(batch, 1)) +
           per_thread * std::size_t(std::max(threads, 1)) + fixed + 2 * samples * input;
  }
};

/// The estimate of training `t` (float; Adam, the default optimiser, keeps the most state).
inline MemoryEstimate training_memory(const Topology& t) {
  constexpr std::size_t f = sizeof(float);
  MemoryEstimate m;
  m.input = t.input.size() * f;
  std::size_t acts = t.input.size(), widest = t.input.size(), kept = 0, thread = 0, turned = 0;
  for (const auto& l : t.layers) {
    const std::size_t in = l.in.size(), out = l.out.size();
    acts += out;
    widest = std::max(widest, out);
    if (l.kind == "conv2d" || l.kind == "conv1d") {
      const std::size_t filters = std::size_t(l.out.c);
      const std::size_t kkc = l.params.empty() ? 0 : l.params[0].count() / filters;
      const std::size_t hw = std::size_t(l.in.h) * std::size_t(l.in.w);
      // per thread: partial weight and bias gradients, one sample's padded input and output
      // gradient, and either its padded output gradient (the direct input gradient, where the
      // input channels fill a vector) or its column gradient (GEMM and col2im)
      const auto& k = l.params.empty() ? std::vector<std::size_t>{} : l.params[0].dims;
      const std::size_t kh = k.size() == 4 ? k[0] : 1, kw = k.size() == 4 ? k[1]
                                                            : k.empty()   ? 1
                                                                          : k[0];
      const std::size_t padded = (std::size_t(l.in.h) + kh - 1) * (std::size_t(l.in.w) + kw - 1);
      const std::size_t cin = std::size_t(l.in.c);
      thread += kkc * filters + filters + hw * filters + padded * cin +
                (cin >= xsimd::batch<float>::size ? padded * filters : hw * kkc);
      turned += kkc * filters; // the kernel turned for the input gradient
    } else if (l.kind == "batchnorm" || l.kind == "dropout") {
      kept += in; // x-hat, the dropout mask
    } else if (l.kind == "maxpool2d" || l.kind == "maxpool1d") {
      kept += out; // argmax indices
    } else if (l.kind.rfind("global_", 0) == 0) {
      kept += std::size_t(l.out.c) * 2;
    } else if (l.kind == "dense") {
      kept += out; // the pre-activation gradient
    }
  }
  m.per_sample = (acts + 2 * widest + kept) * f;
  m.per_thread = thread * f;
  // weights and gradients (float), Adam's m and v (double), the best and the averaged weights
  // and one copy in flight (Weights, float)
  m.fixed = t.parameters() * (2 * f + 2 * sizeof(double) + 3 * f) + turned * f;
  return m;
}

/// "1.6 GB", "420 MB": bytes as a person reads them.
inline std::string memory_text(double bytes) {
  char s[32];
  if (bytes >= 1e9)
    std::snprintf(s, sizeof s, "%.1f GB", bytes / 1e9);
  else
    std::snprintf(s, sizeof s, "%.0f MB", bytes / 1e6);
  return s;
}

/// What a run needing `need` bytes is over, when it is: "--max-memory-mb's 1.0 GB" (the limit
/// `max_memory_mb`, when it is above 0) or "this machine's 24.1 GB"; nothing when it fits or the
/// machine's memory is unknown. The programs that refuse such a run before it starts say it.
inline std::optional<std::string> memory_excess(double need, double max_memory_mb) {
  const double limit = max_memory_mb > 0 ? max_memory_mb * 1e6 : double(machine_memory());
  if (limit <= 0 || need <= limit) return std::nullopt;
  return std::string(max_memory_mb > 0 ? "--max-memory-mb's " : "this machine's ") +
         memory_text(limit);
}

} // namespace cacc::train
