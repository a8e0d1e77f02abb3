#pragma once
/// \file
/// The inference object: a Sequential compiled for one kernel backend, with its weights packed
/// (BatchNorm folded or fused as the plan says) and every activation in a member buffer.
/// `forward` is noexcept and allocates nothing. The object is large (weights and activations are
/// members), so create it once, on the heap or in static storage: `make_network<Net>(weights)`.
#include "cacc/core/backend.hpp"
#include "cacc/core/error.hpp"
#include "cacc/core/plan.hpp"
#include "cacc/core/tensor.hpp"
#include "cacc/core/weights.hpp"

#include <algorithm>
#include <cstddef>
#include <memory>
#include <span>
#include <tuple>
#include <utility>

namespace cacc {

/// What a layer's `stage` template is given: backend, the layouts it reads and writes, what it
/// absorbs from its neighbours, and its index in the layer list.
template <class Backend, Layout In, Layout Out, Fusion F, int Index>
struct StageCtx {
  using backend = Backend;
  static constexpr Layout in = In;
  static constexpr Layout out = Out;
  static constexpr Fusion fusion = F;
  static constexpr int index = Index;
};

namespace detail {
struct AliasStage {
  void prepare(const Weights&) {}
};

/// Copy between a compact H x W x C array and a Layout (halo and padded channels stay zero).
template <Layout L>
inline void to_layout(const float* src, float* dst) noexcept {
  for (int y = 0; y < L.h; ++y)
    for (int x = 0; x < L.w; ++x)
      std::copy_n(src + (std::size_t(y) * L.w + x) * L.c, L.c, dst + L.at(y, x));
}
template <Layout L>
inline void from_layout(const float* src, float* dst) noexcept {
  for (int y = 0; y < L.h; ++y)
    for (int x = 0; x < L.w; ++x)
      std::copy_n(src + L.at(y, x), L.c, dst + (std::size_t(y) * L.w + x) * L.c);
}
} // namespace detail

template <class Seq, class Backend = DefaultBackend>
class Network {
public:
  using sequential = Seq;
  using backend = Backend;
  static constexpr std::size_t depth = Seq::depth;
  static constexpr std::size_t input_size = Seq::input_shape::size;
  static constexpr std::size_t output_size = Seq::output_shape::size;
  static constexpr Plan<depth> plan = detail::make_plan(Seq::infos, Seq::dims, Backend::lanes);

private:
  template <std::size_t I>
  using stage_t =
      std::conditional_t<plan.alias[I], detail::AliasStage,
                         typename Seq::template layer<I>::template stage<
                             StageCtx<Backend, plan.in[I], plan.out[I], plan.fusion[I], int(I)>>>;

  template <class>
  struct stages_of;
  template <std::size_t... Is>
  struct stages_of<std::index_sequence<Is...>> {
    using type = std::tuple<stage_t<Is>...>;
  };
  using Stages = typename stages_of<std::make_index_sequence<depth>>::type;

  alignas(64) float input_[plan.input.elems()]{};
  Stages stages_{};

  template <int I>
  const float* buffer() const noexcept {
    if constexpr (I < 0)
      return input_;
    else if constexpr (plan.alias[I])
      return buffer<plan.src[I]>();
    else
      return std::get<I>(stages_).out;
  }
  template <std::size_t I>
  void run() noexcept {
    if constexpr (!plan.alias[I]) std::get<I>(stages_).run(buffer<plan.src[I]>());
  }

public:
  /// Checks the weights against the compiled topology (throws cacc::Error) and packs them.
  explicit Network(const Weights& w) {
    w.check(Seq::topology());
    std::apply([&](auto&... s) { (s.prepare(w), ...); }, stages_);
  }

  /// One sample: x is H x W x C channels-last, y gets the output (probabilities after Softmax).
  void forward(std::span<const float, input_size> x, std::span<float, output_size> y) noexcept {
    detail::to_layout<plan.input>(x.data(), input_);
    [&]<std::size_t... Is>(std::index_sequence<Is...>) { (run<Is>(), ...); }
    (std::make_index_sequence<depth>{});
    detail::from_layout<plan.out[depth - 1]>(buffer<int(depth) - 1>(), y.data());
  }

  using input_tensor = Tensor<typename Seq::input_shape>;
  using output_tensor = Tensor<typename Seq::output_shape>;

  void forward(const input_tensor& x, output_tensor& y) noexcept { forward(x.span(), y.span()); }

  /// N samples back to back; N = min(x.size() / input_size, y.size() / output_size), returned.
  std::size_t forward_batch(std::span<const float> x, std::span<float> y) noexcept {
    const std::size_t n = std::min(x.size() / input_size, y.size() / output_size);
    for (std::size_t i = 0; i < n; ++i)
      forward(std::span<const float, input_size>(x.data() + i * input_size, input_size),
              std::span<float, output_size>(y.data() + i * output_size, output_size));
    return n;
  }
};

/// A Network on the heap (it holds weights and activations inline, too large for a stack).
template <class Seq, class Backend = DefaultBackend>
std::unique_ptr<Network<Seq, Backend>> make_network(const Weights& w) {
  return std::make_unique<Network<Seq, Backend>>(w);
}

} // namespace cacc
