#pragma once
/// \file
/// Image -> network input with OpenCV (see dsp/preprocess.hpp for the recipe). The same function
/// serves training and prediction; dsp::ThesisTensor makes the same tensor from a window.
#include "cacc/core/error.hpp"
#include "cacc/dsp/preprocess.hpp"
#include "cacc/image/io.hpp"

#include <opencv2/imgproc.hpp>

#include <span>

namespace cacc::image {

/// The resized (and CLAHE-equalised) 8-bit RGB image, size x size.
inline cv::Mat preprocess_u8(const cv::Mat& rgb, const dsp::PreprocessParams& p) {
  if (rgb.empty() || rgb.type() != CV_8UC3) throw Error("preprocess: expected an 8-bit RGB image");
  cv::Mat small;
  cv::resize(rgb, small, cv::Size(p.size, p.size), 0, 0, cv::INTER_AREA);
  if (!p.clahe) return small;
  auto clahe = cv::createCLAHE(p.clip_limit, cv::Size(p.tiles, p.tiles));
  std::vector<cv::Mat> ch;
  cv::split(small, ch);
  for (auto& c : ch) {
    cv::Mat eq;
    clahe->apply(c, eq);
    c = eq;
  }
  cv::Mat out;
  cv::merge(ch, out);
  return out;
}

/// Fills out (size * size * 3 floats, H x W x C) with the preprocessed image in [0, 1].
inline void preprocess(const cv::Mat& rgb, const dsp::PreprocessParams& p, std::span<float> out) {
  const cv::Mat u8 = preprocess_u8(rgb, p);
  if (out.size() != u8.total() * 3) throw Error("preprocess: output has the wrong size");
  const std::uint8_t* src = u8.ptr<std::uint8_t>(0);
  for (std::size_t i = 0; i < out.size(); ++i) out[i] = float(src[i]) / 255.0f;
}

} // namespace cacc::image
