#pragma once
/// \file
/// Global pooling over all pixels (or bins) of each channel, to a flat vector:
///  - GlobalAveragePool: C means (Keras GlobalAveragePooling1D/2D);
///  - GlobalMaxPool:     C maxima (GlobalMaxPooling1D/2D);
///  - GlobalAvgMaxPool:  the two concatenated, means first (Concatenate()([avg, max])): 2C values.
#include "cacc/core/stage.hpp"

#include <algorithm>
#include <string>

namespace cacc {

namespace detail {

template <bool Avg, bool Max>
struct GlobalPoolCore : ParameterFree {
  static_assert(Avg || Max);
  static constexpr LayerInfo info{}; ///< a stage of its own
  static constexpr DynShape out(DynShape in) { return {1, 1, in.c * (int(Avg) + int(Max))}; }

  template <class Ctx>
  struct stage : StageBase<Ctx> {
    using StageBase<Ctx>::I, StageBase<Ctx>::O, StageBase<Ctx>::out;
    static_assert(O.compact() && O.c == I.c * (int(Avg) + int(Max)));
    void run(const float* in) noexcept {
      constexpr int C = I.c;
      float* avg = out;
      float* mx = out + (Avg ? C : 0);
      if constexpr (Avg) std::fill_n(avg, C, 0.0f);
      if constexpr (Max) std::copy_n(in + I.at(0, 0), C, mx);
      for (int y = 0; y < I.h; ++y)
        for (int x = 0; x < I.w; ++x) {
          const float* p = in + I.at(y, x);
          for (int c = 0; c < C; ++c) {
            if constexpr (Avg) avg[c] += p[c];
            if constexpr (Max) mx[c] = std::max(mx[c], p[c]);
          }
        }
      if constexpr (Avg)
        for (int c = 0; c < C; ++c) avg[c] *= 1.0f / float(I.h * I.w);
    }
  };
};

} // namespace detail

struct GlobalAveragePool : detail::GlobalPoolCore<true, false> {
  static constexpr std::string_view kind = "global_avg_pool";
  static std::string canonical() { return "global_avg_pool"; }
};
struct GlobalMaxPool : detail::GlobalPoolCore<false, true> {
  static constexpr std::string_view kind = "global_max_pool";
  static std::string canonical() { return "global_max_pool"; }
};
struct GlobalAvgMaxPool : detail::GlobalPoolCore<true, true> {
  static constexpr std::string_view kind = "global_avg_max_pool";
  static std::string canonical() { return "global_avg_max_pool"; }
};

} // namespace cacc
