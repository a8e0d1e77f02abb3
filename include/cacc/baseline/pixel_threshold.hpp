#pragma once
/// \file
/// The thesis's "state of the art" classifier (its Table 3.1): the weighted grayscale
/// 0.299 R + 0.587 G + 0.114 B of one pixel of the 573 x 420 spectrogram image, compared with
/// fixed ranges in the order No Contact, Contact, Collision; what matches none is Unknown. Three
/// pixels were tried, each on its own: (x, y) = (280, 32), (280, 280), (280, 400).
#include <array>

namespace cacc::baseline {

/// Class ids: 0 No Contact, 1 Contact, 2 Collision, 3 Unknown.
inline constexpr int unknown_class = 3;

struct ThresholdPixel {
  int x, y;
};
inline constexpr std::array<ThresholdPixel, 3> threshold_pixels{
    {{280, 32}, {280, 280}, {280, 400}}};

inline double grayscale(int r, int g, int b) noexcept { return 0.299 * r + 0.587 * g + 0.114 * b; }

/// The thesis's rule for pixel `which` (0, 1, 2) of threshold_pixels, on its grayscale value.
/// The ranges are closed and the value is not rounded, so e.g. 56.5 at pixel 0 is Unknown.
inline int classify_threshold(int which, double v) noexcept {
  switch (which) {
  case 0:
    if (v >= 44 && v <= 56) return 0;
    if (v >= 81 || v <= 39) return 1;
    if ((v >= 40 && v <= 43) || (v >= 57 && v <= 80)) return 2;
    return unknown_class;
  case 1:
    if (v >= 74 && v <= 81) return 0;
    if (v <= 69 || (v >= 82 && v <= 102)) return 1;
    if ((v >= 70 && v <= 73) || v >= 103) return 2;
    return unknown_class;
  default:
    if (v >= 132 && v <= 149) return 0;
    if (v <= 131) return 1;
    if (v >= 150) return 2;
    return unknown_class;
  }
}

} // namespace cacc::baseline
