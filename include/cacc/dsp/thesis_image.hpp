#pragma once
/// \file
/// The thesis's spectrogram image, reproduced: `plt.specgram(window, Fs=1000)`, `tight_layout()`,
/// `axis('off')`, `savefig(bbox_inches='tight', transparent=True, pad_inches=0)` gives a 573 x 420
/// RGBA image of one FFT segment (100 samples zero-padded to 256): all columns equal, pixel row r
/// showing bin 128 - floor(r * 129 / 421 + 0.462) (the axes are 421 px tall, the tight box keeps
/// 420; measured from matplotlib 3.6's output and checked against its renders in the tests), colour
/// viridis[floor(256 (Z - Zmin) / (Zmax - Zmin))] with per-image limits, alpha 255.
/// Note what this loses: the image of x equals the image of 7.5 x.
#include "cacc/dsp/viridis_lut.hpp"

#include <algorithm>
#include <array>
#include <cstdint>

namespace cacc::dsp::thesis_image {

inline constexpr int width = 573;
inline constexpr int height = 420;
inline constexpr int bins = 129;

/// The FFT bin shown by pixel row r (row 0 = 500 Hz at the top, rows 417-419 = 0 Hz).
constexpr int row_bin(int r) { return bins - 1 - int(r * 129.0 / 421.0 + 0.462); }

inline constexpr std::array<std::uint8_t, height> row_bins = [] {
  std::array<std::uint8_t, height> a{};
  for (int r = 0; r < height; ++r) a[std::size_t(r)] = std::uint8_t(row_bin(r));
  return a;
}();

/// Colour-map indices of the 129 dB values of one window, with per-image limits (a constant
/// spectrum maps to index 0, as matplotlib's Normalize does when vmin == vmax).
inline void colour_indices(const double* z, std::uint8_t* idx) noexcept {
  const auto [lo, hi] = std::minmax_element(z, z + bins);
  const double zmin = *lo, range = *hi - *lo;
  for (int k = 0; k < bins; ++k) {
    int i = range > 0 ? int((z[k] - zmin) / range * 256.0) : 0;
    idx[k] = std::uint8_t(std::clamp(i, 0, 255));
  }
}

/// The full RGBA image (row-major, 4 bytes a pixel) from the colour indices of the 129 bins.
inline void render_rgba(const std::uint8_t* idx, std::uint8_t* rgba) noexcept {
  for (int r = 0; r < height; ++r) {
    const auto& c = viridis_lut[idx[row_bins[std::size_t(r)]]];
    std::uint8_t* row = rgba + std::size_t(r) * width * 4;
    for (int x = 0; x < width; ++x) {
      row[4 * x + 0] = c[0];
      row[4 * x + 1] = c[1];
      row[4 * x + 2] = c[2];
      row[4 * x + 3] = 255;
    }
  }
}

} // namespace cacc::dsp::thesis_image
