#pragma once
/// \file
/// The spectrum profile a thesis image shows, read back from its pixels (viridis inverted).
#include "cacc/core/error.hpp"
#include "cacc/dsp/profile.hpp"

#include <opencv2/core.hpp>

#include <string>

namespace cacc::image {

/// The spectrum profile (dsp/profile.hpp) an RGB thesis image shows; `what` names it in errors.
/// The absolute-level channel is not in an image: asking for it is an error.
inline void image_profile(const cv::Mat& rgb, const dsp::ProfileParams& p, float* out,
                          const std::string& what) {
  if (p.absolute)
    throw Error(what + ": a thesis image has no absolute level (its colours are scaled per "
                       "window): the profile_abs representation needs logs");
  const cv::Mat c = rgb.isContinuous() ? rgb : rgb.clone();
  const auto idx = dsp::thesis_image_indices(c.ptr<std::uint8_t>(), c.cols, c.rows, what);
  dsp::profile_from_indices(idx.data(), nullptr, p, out);
}

} // namespace cacc::image
