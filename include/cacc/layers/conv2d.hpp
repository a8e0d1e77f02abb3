#pragma once
/// \file
/// Convolutions, stride 1, 'same' padding, Keras kernel layout:
///  - Conv2D<filters, kernel, activation>: kernel [k, k, cin, cout];
///  - Conv1D<filters, kernel, activation>: along the width of a 1 x W x C input (a profile of W
///    bins), kernel [k, cin, cout] (Keras' Conv1D). In memory it is the 1 x k case of the 2-D
///    kernels, so both share one implementation.
#include "cacc/core/layer.hpp"
#include "cacc/core/weights.hpp"
#include "cacc/kernels/conv2d_scalar.hpp"
#include "cacc/kernels/conv2d_simd.hpp"
#include "cacc/kernels/winograd_simd.hpp"
#include "cacc/layers/detail/fold.hpp"

#include <optional>
#include <string>
#include <vector>

namespace cacc {

namespace detail {

/// What Conv2D and Conv1D share: a KH x KW kernel (odd sizes) over a channels-last input.
template <int Filters, int KH, int KW, Act A>
struct ConvCore {
  static constexpr LayerInfo info = LayerInfo::linear_map(A, KH > KW ? KH : KW);
  static constexpr DynShape out(DynShape in) { return {in.h, in.w, Filters}; }
  static constexpr double flops(DynShape in) {
    return 2.0 * in.h * in.w * Filters * KH * KW * in.c;
  }

  template <class Ctx>
  struct stage {
    static constexpr Layout I = Ctx::in, O = Ctx::out;
    static constexpr Fusion F = Ctx::fusion;
    static constexpr bool epi = F.bn_epi >= 0;
    using Bk = typename Ctx::backend;
    /// 3 x 3 layers with whole 2 x 2 tiles and 16 or more input channels run as Winograd
    /// F(2 x 2, 3 x 3) on SIMD backends (cacc/kernels/winograd_simd.hpp), the rest directly.
    static constexpr bool wino = kernels::winograd::applies<I, O, KH, KW, Bk::lanes>();
    static constexpr kernels::winograd::Plan wp = kernels::winograd::plan<I, O, Bk::lanes>();
    static constexpr std::size_t wsize = std::size_t(KH) * KW * I.c * O.cs;
    alignas(64) float out[O.elems()]{};
    alignas(64) float w[wino ? std::size_t(16) * I.c * O.cs : wsize]{}; ///< kernel or U = G g G^T
    alignas(64) float b[O.cs]{};
    alignas(64) float es[epi ? O.cs : 1]{};
    alignas(64) float et[epi ? O.cs : 1]{};
    alignas(64) float wv[wino ? wp.vsize : 1]{}; ///< Winograd scratch: transformed inputs
    alignas(64) float wm[wino ? wp.msize : 1]{}; ///< ... and their products with U

    void prepare(const Weights& wt) {
      const auto& own = wt.layers[Ctx::index];
      std::optional<detail::Affine> fold;
      if constexpr (F.bn_fold >= 0) fold = detail::bn_affine(wt.layers[F.bn_fold]);
      if constexpr (wino) {
        std::vector<float> packed(wsize);
        detail::pack_linear(own.arrays[0], own.arrays[1], std::size_t(KH) * KW * I.c, Filters, O.cs,
                            nullptr, fold ? &*fold : nullptr, packed.data(), b);
        kernels::winograd::transform_filter(packed.data(), I.c, O.cs, w);
      } else {
        detail::pack_linear(own.arrays[0], own.arrays[1], std::size_t(KH) * KW * I.c, Filters, O.cs,
                            nullptr, fold ? &*fold : nullptr, w, b);
      }
      if constexpr (epi) detail::pack_affine(detail::bn_affine(wt.layers[F.bn_epi]), es, et);
    }
    void run(const float* in) noexcept {
      if constexpr (Bk::lanes == 1)
        kernels::scalar::conv2d<I, O, KH, KW, F.act, epi>(in, w, b, es, et, out);
      else if constexpr (wino)
        kernels::winograd::conv3x3<Bk, I, O, F.act, epi>(in, w, b, es, et, wv, wm, out);
      else
        kernels::simd::conv2d<Bk, I, O, KH, KW, F.act, epi>(in, w, b, es, et, out);
    }
  };
};

} // namespace detail

template <int Filters, int Kernel, Act A = Act::linear>
struct Conv2D : detail::ConvCore<Filters, Kernel, Kernel, A> {
  static_assert(Filters > 0, "cacc: Conv2D needs at least one filter");
  static_assert(Kernel > 0 && Kernel % 2 == 1,
                "cacc: Conv2D kernel must be odd ('same' padding with stride 1)");
  static constexpr std::string_view kind = "conv2d";
  template <int I, class In>
  static constexpr bool check() {
    return true;
  }
  static std::string canonical() {
    return "conv2d(" + std::to_string(Filters) + "," + std::to_string(Kernel) + "," +
           std::string(act_name(A)) + ")";
  }
  static std::vector<ParamSpec> params(DynShape in) {
    return {{"kernel",
             {std::size_t(Kernel), std::size_t(Kernel), std::size_t(in.c), std::size_t(Filters)}},
            {"bias", {std::size_t(Filters)}}};
  }
};

template <int Filters, int Kernel, Act A = Act::linear>
struct Conv1D : detail::ConvCore<Filters, 1, Kernel, A> {
  static_assert(Filters > 0, "cacc: Conv1D needs at least one filter");
  static_assert(Kernel > 0 && Kernel % 2 == 1,
                "cacc: Conv1D kernel must be odd ('same' padding with stride 1)");
  static constexpr std::string_view kind = "conv1d";
  template <int I, class In>
  static constexpr bool check() {
    static_assert(In::h == 1, "cacc: Conv1D needs a 1 x W x C input (a profile of W bins; I and "
                              "In in the instantiation note are the layer index and its input "
                              "shape)");
    return true;
  }
  static std::string canonical() {
    return "conv1d(" + std::to_string(Filters) + "," + std::to_string(Kernel) + "," +
           std::string(act_name(A)) + ")";
  }
  static std::vector<ParamSpec> params(DynShape in) {
    return {{"kernel", {std::size_t(Kernel), std::size_t(in.c), std::size_t(Filters)}},
            {"bias", {std::size_t(Filters)}}};
  }
};

} // namespace cacc
