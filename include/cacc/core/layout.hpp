#pragma once
/// \file
/// How an activation tensor sits in memory inside a Network: channels-last, with a zero halo of
/// `pad` pixels (so the next convolution needs no bounds checks) and a channel stride `cs` >= c
/// (a multiple of the SIMD width for tensors that SIMD kernels write).
#include <cstddef>

namespace cacc {

struct Layout {
  int h = 1, w = 1, c = 1, pad = 0, cs = 1;

  constexpr int row() const { return w + 2 * pad; } ///< pixels per stored row
  constexpr std::size_t elems() const { return std::size_t(h + 2 * pad) * row() * cs; }
  /// Offset of interior pixel (y, x), channel 0.
  constexpr std::size_t at(int y, int x) const {
    return (std::size_t(y + pad) * row() + (x + pad)) * cs;
  }
  constexpr bool compact() const { return pad == 0 && cs == c; }
  constexpr bool operator==(const Layout&) const = default;
};

constexpr int round_up(int n, int m) { return (n + m - 1) / m * m; }

} // namespace cacc
