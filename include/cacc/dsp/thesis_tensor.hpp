#pragma once
/// \file
/// From a torque window straight to the network input the thesis's image would become, without
/// drawing the image: PSD -> dB -> colour indices -> area-resized rows (precomputed weights of the
/// 129 bins per output row) -> CLAHE -> [0, 1]. Because every column of a thesis image is equal,
/// only `size` rows are computed. Equals the OpenCV image path (tests check it pixel for pixel).
/// Plans and buffers are made in the constructor; `compute` allocates nothing.
#include "cacc/dsp/opencv_compat.hpp"
#include "cacc/dsp/preprocess.hpp"
#include "cacc/dsp/psd.hpp"
#include "cacc/dsp/thesis_image.hpp"

#include <array>
#include <cstdint>
#include <span>
#include <vector>

namespace cacc::dsp {

/// OpenCV's INTER_AREA from the image's 420 rows to `size` rows, with the rows grouped by the bin
/// they show: for each output row, (bin, weight) pairs. Columns are constant, so the horizontal
/// pass leaves each value as it is.
inline std::vector<std::vector<std::pair<int, double>>> thesis_row_weights(int size) {
  const auto tab = opencv::area_weights(thesis_image::height, size);
  std::vector<std::vector<std::pair<int, double>>> out(tab.size());
  for (std::size_t y = 0; y < tab.size(); ++y) {
    std::array<double, thesis_image::bins> w{};
    for (auto [row, a] : tab[y]) w[thesis_image::row_bins[std::size_t(row)]] += a;
    for (int b = 0; b < thesis_image::bins; ++b)
      if (w[std::size_t(b)] > 0) out[y].emplace_back(b, w[std::size_t(b)]);
  }
  return out;
}

class ThesisTensor {
public:
  static constexpr int channels = 3;

  explicit ThesisTensor(PreprocessParams p = {}, SpecgramParams s = {})
      : p_(p), spec_(s), psd_(std::size_t(spec_.bins())), z_(psd_.size()), idx_(psd_.size()),
        rows_(std::size_t(p.size) * channels), clahe_out_(std::size_t(p.size) * p.size),
        lut_(std::size_t(p.tiles) * 256) {
    if (spec_.bins() != thesis_image::bins)
      throw Error("the thesis image needs NFFT 256 (129 bins)");
    if (p.size < 1 || p.tiles < 1 || p.tiles > p.size)
      throw Error("preprocessing: size and tiles must be positive, tiles <= size");
    weights_ = thesis_row_weights(p.size);
  }

  const PreprocessParams& params() const noexcept { return p_; }
  std::size_t size() const noexcept { return std::size_t(p_.size) * p_.size * channels; }

  /// window: the samples of one window (at most NFFT; 100 for the thesis); out: size() floats,
  /// H x W x 3 channels-last RGB in [0, 1].
  void compute(std::span<const double> window, float* out) noexcept {
    const std::size_t n = std::min<std::size_t>(window.size(), std::size_t(spec_.params().nfft));
    spec_.segment_psd(window.data(), n, psd_.data());
    for (std::size_t k = 0; k < psd_.size(); ++k) z_[k] = to_db(psd_[k]);
    thesis_image::colour_indices(z_.data(), idx_.data());
    const int s = p_.size;
    for (int y = 0; y < s; ++y)
      for (int c = 0; c < channels; ++c) {
        double v = 0;
        for (auto [b, w] : weights_[std::size_t(y)]) v += w * viridis_lut[idx_[std::size_t(b)]][c];
        rows_[std::size_t(c) * s + y] = opencv::saturate_u8(float(v));
      }
    for (int c = 0; c < channels; ++c) {
      const std::uint8_t* col = rows_.data() + std::size_t(c) * s;
      if (p_.clahe) {
        opencv::clahe_constant_columns(col, s, s, p_.tiles, p_.tiles, p_.clip_limit, lut_.data(),
                                       clahe_out_.data());
        for (std::size_t i = 0; i < clahe_out_.size(); ++i)
          out[i * channels + c] = float(clahe_out_[i]) / 255.0f;
      } else {
        for (int y = 0; y < s; ++y)
          for (int x = 0; x < s; ++x)
            out[(std::size_t(y) * s + x) * channels + c] = float(col[y]) / 255.0f;
      }
    }
  }

  /// The 129 dB values and colour indices of the last window (for rendering and tests).
  std::span<const double> db() const noexcept { return z_; }
  std::span<const std::uint8_t> indices() const noexcept { return idx_; }

private:
  PreprocessParams p_;
  Specgram spec_;
  std::vector<double> psd_, z_;
  std::vector<std::uint8_t> idx_, rows_, clahe_out_, lut_;
  std::vector<std::vector<std::pair<int, double>>> weights_;
};

} // namespace cacc::dsp
