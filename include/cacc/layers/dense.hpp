#pragma once
/// \file
/// Dense<units, activation> on a flat input; Keras kernel [in, out].
#include "cacc/core/layer.hpp"
#include "cacc/core/weights.hpp"
#include "cacc/kernels/dense_scalar.hpp"
#include "cacc/kernels/dense_simd.hpp"
#include "cacc/layers/detail/fold.hpp"

#include <optional>
#include <string>

namespace cacc {

template <int Units, Act A = Act::linear>
struct Dense {
  static_assert(Units > 0, "cacc: Dense needs at least one unit");
  static constexpr std::string_view kind = "dense";
  static constexpr LayerInfo info = LayerInfo::linear_map(A, 0, true);
  static constexpr DynShape out(DynShape) { return {1, 1, Units}; }
  static constexpr double flops(DynShape in) { return 2.0 * double(in.size()) * Units; }
  template <int I, class In>
  static constexpr bool check() {
    static_assert(In::flat, "cacc: Dense needs a flat input (H = W = 1): put Flatten before it "
                            "(I and In in the instantiation note are the layer index and "
                            "its input shape)");
    return true;
  }
  static std::string canonical() {
    return "dense(" + std::to_string(Units) + "," + std::string(act_name(A)) + ")";
  }
  static std::vector<ParamSpec> params(DynShape in) {
    return {{"kernel", {in.size(), std::size_t(Units)}}, {"bias", {std::size_t(Units)}}};
  }

  template <class Ctx>
  struct stage {
    static constexpr Layout I = Ctx::in, O = Ctx::out;
    static constexpr Fusion F = Ctx::fusion;
    static constexpr int N = I.c;
    static constexpr bool epi = F.bn_epi >= 0;
    alignas(64) float out[O.elems()]{};
    alignas(64) float w[std::size_t(N) * O.cs]{};
    alignas(64) float b[O.cs]{};
    alignas(64) float es[epi ? O.cs : 1]{};
    alignas(64) float et[epi ? O.cs : 1]{};

    void prepare(const Weights& wt) {
      const auto& own = wt.layers[Ctx::index];
      std::optional<detail::Affine> fin, fout;
      if constexpr (F.bn_in >= 0) fin = detail::bn_affine(wt.layers[F.bn_in]);
      if constexpr (F.bn_fold >= 0) fout = detail::bn_affine(wt.layers[F.bn_fold]);
      detail::pack_linear(own.arrays[0], own.arrays[1], N, Units, O.cs, fin ? &*fin : nullptr,
                          fout ? &*fout : nullptr, w, b);
      if constexpr (epi) detail::pack_affine(detail::bn_affine(wt.layers[F.bn_epi]), es, et);
    }
    void run(const float* in) noexcept {
      using Bk = typename Ctx::backend;
      if constexpr (Bk::lanes == 1)
        kernels::scalar::dense<N, O.cs, F.act, epi>(in, w, b, es, et, out);
      else
        kernels::simd::dense<Bk, N, O.cs, F.act, epi>(in, w, b, es, et, out);
    }
  };
};

} // namespace cacc
