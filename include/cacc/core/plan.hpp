#pragma once
/// \file
/// The compile-time inference plan: which layers run as their own stage and which are absorbed
/// into a neighbour (BatchNorm folded into weights where that is exact, fused into an epilogue
/// otherwise; ReLU fused; Dropout and compact Flatten free), and how every stage's output is laid
/// out (halo for the next convolution, SIMD channel stride).
#include "cacc/core/activation.hpp"
#include "cacc/core/layer.hpp"
#include "cacc/core/layout.hpp"
#include "cacc/core/shape.hpp"

#include <array>
#include <cstddef>

namespace cacc {

template <std::size_t N>
struct Plan {
  std::array<bool, N> alias{}; ///< true: no stage of its own; its output is its input's buffer
  std::array<int, N> src{}; ///< index of the stage whose buffer is this layer's input (-1: input)
  std::array<Layout, N> in{}, out{};
  std::array<Fusion, N> fusion{};
  Layout input{};
};

namespace detail {

using Absorbed = LayerInfo::Absorbed;

template <std::size_t N>
constexpr Plan<N> make_plan(const std::array<LayerInfo, N>& info,
                            const std::array<DynShape, N + 1>& dims, int lanes) {
  Plan<N> p{};
  p.input = Layout{dims[0].h, dims[0].w, dims[0].c, 0, dims[0].c};

  // Pass 1: roles, fusions and channel strides, in data-flow order.
  int producer = -1;
  int cur_cs = dims[0].c;
  for (std::size_t i = 0; i < N; ++i) {
    p.src[i] = producer;
    const Absorbed op = info[i].absorbed;
    const bool lin = producer >= 0 && info[producer].linear;
    Fusion dummy{};
    Fusion& pf = producer >= 0 ? p.fusion[producer] : dummy;
    bool alias = false;
    if (op == Absorbed::identity) {
      alias = true;
    } else if (op == Absorbed::relu) {
      if (lin && pf.act == Act::linear && pf.bn_epi < 0) {
        pf.act = Act::relu;
        alias = true;
      }
    } else if (op == Absorbed::batchnorm) {
      std::size_t next = i + 1;
      while (next < N && info[next].absorbed == Absorbed::identity) ++next;
      if (lin && pf.act == Act::linear && pf.bn_epi < 0 && pf.bn_fold < 0) {
        pf.bn_fold = int(i);
        alias = true;
      } else if (next < N && info[next].folds_batchnorm_before && p.fusion[next].bn_in < 0) {
        p.fusion[next].bn_in = int(i);
        alias = true;
      } else if (lin && pf.bn_epi < 0) {
        pf.bn_epi = int(i);
        alias = true;
      }
    } else if (op == Absorbed::flatten) {
      alias = (cur_cs == dims[i].c); // no channel padding: the bytes are already in Keras order
    }
    p.alias[i] = alias;
    if (!alias) {
      p.fusion[i].act = info[i].act;
      const int c = dims[i + 1].c;
      if (info[i].linear)
        cur_cs = round_up(c, lanes);
      else if (!info[i].keeps_channel_stride)
        cur_cs = c;
      p.out[i] = Layout{dims[i + 1].h, dims[i + 1].w, c, 0, cur_cs};
      producer = int(i);
    }
  }

  // Pass 2: each buffer gets the halo its consumer needs (a conv reads kernel / 2 around).
  for (std::size_t j = 0; j < N; ++j) {
    if (p.alias[j] || !info[j].linear || info[j].kernel == 0) continue;
    const int need = info[j].kernel / 2;
    Layout& l = p.src[j] < 0 ? p.input : p.out[p.src[j]];
    if (l.pad < need) l.pad = need;
  }

  // Pass 3: in/out layouts along the chain; aliases see their input's buffer.
  for (std::size_t i = 0; i < N; ++i) {
    p.in[i] = i == 0 ? p.input : p.out[i - 1];
    if (p.alias[i]) {
      p.out[i] = p.in[i];
      if (info[i].absorbed == Absorbed::flatten) {
        const int n = dims[i + 1].c;
        p.out[i] = Layout{1, 1, n, 0, n};
      }
    }
  }
  return p;
}

} // namespace detail
} // namespace cacc
