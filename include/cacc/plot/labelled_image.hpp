#pragma once
/// \file
/// An input image with the class it was given written on it, as the thesis's figure showed its
/// predictions: black on a white box, red where the true class is known and differs.
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <string>

namespace cacc::plot {

/// A copy of RGB image `rgb` with `text` (e.g. "Collision 0.97") in its top-left corner; `wrong`:
/// in red (the prediction differs from the known true class).
inline cv::Mat labelled_image(const cv::Mat& rgb, const std::string& text, bool wrong) {
  cv::Mat shown = rgb.clone();
  const double scale = std::max(0.5, rgb.cols / 600.0);
  int base = 0;
  const cv::Size ts = cv::getTextSize(text, cv::FONT_HERSHEY_SIMPLEX, scale, 2, &base);
  cv::rectangle(shown, {5, 5}, {15 + ts.width, 15 + ts.height + base}, {255, 255, 255}, cv::FILLED);
  cv::putText(shown, text, {10, 10 + ts.height}, cv::FONT_HERSHEY_SIMPLEX, scale,
              wrong ? cv::Scalar(200, 0, 0) : cv::Scalar(0, 0, 0), 2, cv::LINE_AA);
  return shown;
}

} // namespace cacc::plot
