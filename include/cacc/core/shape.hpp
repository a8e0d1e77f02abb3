#pragma once
/// \file
/// Compile-time tensor shapes (channels-last H x W x C, as Keras).
#include <cstddef>
#include <string>

namespace cacc {

/// The shape of one sample: height, width, channels. A flat vector of N values is Shape<1, 1, N>.
template <int H, int W, int C>
struct Shape {
  static_assert(H > 0 && W > 0 && C > 0, "cacc: every dimension of a shape must be positive");
  static constexpr int h = H;
  static constexpr int w = W;
  static constexpr int c = C;
  static constexpr std::size_t size = std::size_t(H) * W * C;
  static constexpr bool flat = (H == 1 && W == 1);
};

/// A shape known only at run time; used by file formats and error messages.
struct DynShape {
  int h = 0, w = 0, c = 0;
  constexpr std::size_t size() const { return std::size_t(h) * w * c; }
  constexpr bool operator==(const DynShape&) const = default;
  std::string str() const {
    return std::to_string(h) + "x" + std::to_string(w) + "x" + std::to_string(c);
  }
};

template <class S>
constexpr DynShape dyn_shape() {
  return {S::h, S::w, S::c};
}

} // namespace cacc
