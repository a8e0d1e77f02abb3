#pragma once
/// \file
/// A confusion matrix as a picture (cacc-evaluate's confusion.png): true classes down, predicted
/// across, each cell's count on a shade of its row's share (white 0, red 1), the accuracy below.
#include "cacc/train/metrics.hpp"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cstdio>
#include <string>
#include <vector>

namespace cacc::plot {

/// A cell's shade (BGR) for the share of its row's samples it holds.
inline cv::Scalar confusion_shade(double share) {
  const int v = 255 - int(200 * share);
  return cv::Scalar(v, v, 255);
}

/// The picture's geometry: cell (t, p) spans [left + p cell, top + t cell] to 2 pixels short of
/// the next cell.
struct ConfusionFrame {
  int cell = 110, left = 200, top = 90;
};

inline cv::Mat plot_confusion(const train::Confusion& cm, const std::vector<std::string>& names) {
  const ConfusionFrame f;
  const int cell = f.cell, left = f.left, top = f.top, k = int(cm.classes);
  if (names.size() != cm.classes)
    throw Error("plot_confusion: " + std::to_string(names.size()) + " names for " +
                std::to_string(cm.classes) + " classes");
  cv::Mat img(top + k * cell + 60, left + k * cell + 40, CV_8UC3, cv::Scalar(255, 255, 255));
  cv::putText(img, "true \\ predicted", {10, 40}, cv::FONT_HERSHEY_SIMPLEX, 0.6, {0, 0, 0}, 1,
              cv::LINE_AA);
  for (int t = 0; t < k; ++t) {
    const double row = double(std::max<std::size_t>(cm.support(std::size_t(t)), 1));
    cv::putText(img, names[std::size_t(t)], {10, top + t * cell + cell / 2},
                cv::FONT_HERSHEY_SIMPLEX, 0.55, {0, 0, 0}, 1, cv::LINE_AA);
    for (int p = 0; p < k; ++p) {
      const double share = double(cm.at(std::size_t(t), std::size_t(p))) / row;
      cv::rectangle(img, {left + p * cell, top + t * cell},
                    {left + (p + 1) * cell - 2, top + (t + 1) * cell - 2}, confusion_shade(share),
                    cv::FILLED);
      cv::putText(img, std::to_string(cm.at(std::size_t(t), std::size_t(p))),
                  {left + p * cell + 20, top + t * cell + cell / 2 + 8}, cv::FONT_HERSHEY_SIMPLEX,
                  0.7, {0, 0, 0}, 2, cv::LINE_AA);
    }
  }
  for (int p = 0; p < k; ++p)
    cv::putText(img, names[std::size_t(p)], {left + p * cell + 5, top - 12},
                cv::FONT_HERSHEY_SIMPLEX, 0.45, {0, 0, 0}, 1, cv::LINE_AA);
  char buf[64];
  std::snprintf(buf, sizeof buf, "accuracy %.4f (%zu samples)", cm.accuracy(), cm.total());
  cv::putText(img, buf, {10, top + k * cell + 35}, cv::FONT_HERSHEY_SIMPLEX, 0.6, {0, 0, 0}, 1,
              cv::LINE_AA);
  return img;
}

} // namespace cacc::plot
