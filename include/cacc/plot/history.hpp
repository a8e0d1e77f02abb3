#pragma once
/// \file
/// Training curves (loss and accuracy, training and validation) as a picture.
#include "cacc/plot/axis.hpp"
#include "cacc/train/fit.hpp"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

namespace cacc::plot {

inline cv::Mat plot_history(const train::History& h, const std::string& title) {
  const int W = 1260, H = 500, pw = 520, ph = 380, top = 60, left = 70;
  cv::Mat img(H, W, CV_8UC3, cv::Scalar(255, 255, 255));
  cv::putText(img, title, {left, 30}, cv::FONT_HERSHEY_SIMPLEX, 0.6, {0, 0, 0}, 1, cv::LINE_AA);
  const std::size_t n = h.epochs.size();
  auto panel = [&](int x0, const char* name, auto train_of, auto val_of, bool unit) {
    double lo = unit ? 0.0 : 1e300, hi = unit ? 1.0 : -1e300;
    for (const auto& e : h.epochs)
      for (double v : {train_of(e), val_of(e)})
        if (!unit && std::isfinite(v)) lo = std::min(lo, v), hi = std::max(hi, v);
    if (hi <= lo) hi = lo + 1;
    // Gridlines and round-number ticks: values on the left, epochs below.
    y_axis(img, x0, top, x0 + pw, top + ph, lo, hi, 5);
    if (n > 1) x_axis(img, x0, top, x0 + pw, top + ph, 1, double(n), 8, "", true);
    cv::rectangle(img, {x0, top}, {x0 + pw, top + ph}, {150, 150, 150}, 1);
    cv::putText(img, name, {x0, top - 8}, cv::FONT_HERSHEY_SIMPLEX, 0.5, {0, 0, 0}, 1, cv::LINE_AA);
    auto pt = [&](std::size_t i, double v) {
      return cv::Point(x0 + int(n > 1 ? double(i) / double(n - 1) * pw : 0),
                       top + ph - int((v - lo) / (hi - lo) * ph));
    };
    for (int s = 0; s < 2; ++s) {
      std::vector<cv::Point> pts;
      for (std::size_t i = 0; i < n; ++i) {
        const double v = s == 0 ? train_of(h.epochs[i]) : val_of(h.epochs[i]);
        if (std::isfinite(v)) pts.push_back(pt(i, v));
      }
      cv::polylines(img, pts, false, s == 0 ? cv::Scalar(30, 80, 200) : cv::Scalar(220, 120, 30), 2,
                    cv::LINE_AA);
    }
    cv::putText(img, n > 1 ? "epoch" : "epoch 1", {x0 + pw / 2 - 25, top + ph + 40},
                cv::FONT_HERSHEY_SIMPLEX, 0.45, {0, 0, 0}, 1, cv::LINE_AA);
  };
  panel(
      left, "loss", [](const train::EpochLog& e) { return e.loss; },
      [](const train::EpochLog& e) { return e.val_loss; }, false);
  panel(
      left + pw + 90, "accuracy", [](const train::EpochLog& e) { return e.accuracy; },
      [](const train::EpochLog& e) { return e.val_accuracy; }, true);
  cv::putText(img, "training", {W - 260, 30}, cv::FONT_HERSHEY_SIMPLEX, 0.5, {30, 80, 200}, 2,
              cv::LINE_AA);
  cv::putText(img, "validation", {W - 150, 30}, cv::FONT_HERSHEY_SIMPLEX, 0.5, {220, 120, 30}, 2,
              cv::LINE_AA);
  return img;
}

} // namespace cacc::plot
