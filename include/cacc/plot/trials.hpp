#pragma once
/// \file
/// A search's trials (cacc-tune's report.png): each completed trial's objective as a dot against
/// its id, and the best so far as a step line, on round-number axes.
#include "cacc/plot/axis.hpp"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <string>
#include <utility>
#include <vector>

namespace cacc::plot {

/// Trials' objective values `pts` (trial id, value; completed trials only) as dots, and the best
/// so far as a step line (`lower_is_better`: a loss), titled `title`.
inline cv::Mat plot_trials(const std::vector<std::pair<int, double>>& pts, bool lower_is_better,
                           const std::string& title) {
  const int W = 900, H = 460, left = 80, top = 50, pw = 780, ph = 340;
  cv::Mat img(H, W, CV_8UC3, cv::Scalar(255, 255, 255));
  const bool loss = lower_is_better;
  double lo = 1e300, hi = -1e300;
  int last = 1;
  for (const auto& [id, v] : pts)
    lo = std::min(lo, v), hi = std::max(hi, v), last = std::max(last, id);
  if (pts.empty()) lo = 0, hi = 1;
  if (hi - lo < 1e-6) lo -= 0.05, hi += 0.05;
  const double pad = 0.05 * (hi - lo);
  lo -= pad, hi += pad;
  auto P = [&](int id, double v) {
    return cv::Point(left + int(double(id) / double(last) * pw),
                     top + ph - int((v - lo) / (hi - lo) * ph));
  };
  y_axis(img, left, top, left + pw, top + ph, lo, hi, 5);
  if (last > 0) x_axis(img, left, top, left + pw, top + ph, 0, double(last), 10, "", true);
  cv::rectangle(img, {left, top}, {left + pw, top + ph}, {150, 150, 150}, 1);
  cv::putText(img, title, {left, 30}, cv::FONT_HERSHEY_SIMPLEX, 0.6, {0, 0, 0}, 1, cv::LINE_AA);
  std::vector<cv::Point> best_line;
  double best = loss ? 1e300 : -1e300;
  for (const auto& [id, v] : pts) {
    cv::circle(img, P(id, v), 4, {220, 120, 30}, cv::FILLED, cv::LINE_AA);
    best = loss ? std::min(best, v) : std::max(best, v);
    if (!best_line.empty()) best_line.push_back({P(id, best).x, best_line.back().y});
    best_line.push_back(P(id, best));
  }
  if (best_line.size() > 1) cv::polylines(img, best_line, false, {30, 80, 200}, 2, cv::LINE_AA);
  cv::putText(img, "trial", {left + pw / 2 - 20, top + ph + 42}, cv::FONT_HERSHEY_SIMPLEX, 0.45,
              {0, 0, 0}, 1, cv::LINE_AA);
  cv::putText(img, "trial", {W - 230, 30}, cv::FONT_HERSHEY_SIMPLEX, 0.5, {220, 120, 30}, 2,
              cv::LINE_AA);
  cv::putText(img, "best so far", {W - 160, 30}, cv::FONT_HERSHEY_SIMPLEX, 0.5, {30, 80, 200}, 2,
              cv::LINE_AA);
  return img;
}

} // namespace cacc::plot
