#pragma once
/// \file
/// An operating-point sweep (realtime/calibrate.hpp) as a picture: recall against false alarms a
/// minute, one curve per Collision confirmation count through its Collision probabilities, the
/// false-alarm budget as a vertical line and the chosen point circled (cacc-calibrate's plot).
#include "cacc/plot/axis.hpp"
#include "cacc/realtime/calibrate.hpp"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <optional>
#include <string>
#include <vector>

namespace cacc::plot {

/// Where a sweep plot puts its points: the plot area and the false-alarm axis's end (twice the
/// budget, or the most alarms a row has); false alarms on a square-root scale (the interesting
/// part is near 0).
struct SweepFrame {
  int left = 80, top = 50, width = 640, height = 420;
  double max_alarms = 1;
  cv::Point at(double alarms_per_min, double recall) const {
    return {left + int(std::sqrt(alarms_per_min / max_alarms) * width),
            top + height - int(recall * height)};
  }
};

inline SweepFrame sweep_frame(const std::vector<rt::SweepRow>& rows, double max_alarms_per_min) {
  SweepFrame f;
  f.max_alarms = max_alarms_per_min * 2;
  for (const auto& r : rows)
    f.max_alarms = std::max(f.max_alarms, r.detection.false_alarms_per_min());
  if (!(f.max_alarms > 0)) f.max_alarms = 1;
  return f;
}

inline cv::Mat plot_sweep(const std::vector<rt::SweepRow>& rows, double max_alarms_per_min,
                          std::optional<std::size_t> chosen, const std::string& title) {
  const int W = 900, H = 560;
  const SweepFrame f = sweep_frame(rows, max_alarms_per_min);
  const int left = f.left, top = f.top, pw = f.width, ph = f.height;
  cv::Mat img(H, W, CV_8UC3, cv::Scalar(255, 255, 255));
  const auto font = cv::FONT_HERSHEY_SIMPLEX;
  cv::putText(img, title, {left, 28}, font, 0.55, {0, 0, 0}, 1, cv::LINE_AA);
  // Recall on round-number ticks with gridlines; false alarms at round numbers on their
  // square-root scale.
  y_axis(img, left, top, left + pw, top + ph, 0, 1, 5);
  char b[96];
  for (double fa : nice_ticks(0, f.max_alarms, 8)) {
    const int x = f.at(fa, 0).x;
    cv::line(img, {x, top + 1}, {x, top + ph - 1}, grid_ink, 1);
    std::snprintf(b, sizeof b, "%g", fa);
    cv::putText(img, b, f.at(fa, 0) + cv::Point(-8, 18), font, 0.4, {0, 0, 0}, 1, cv::LINE_AA);
  }
  cv::rectangle(img, {left, top}, {left + pw, top + ph}, {150, 150, 150}, 1);
  cv::putText(img, "false alarms a minute (square-root scale)", {left + pw / 2 - 150, H - 20}, font,
              0.45, {0, 0, 0}, 1, cv::LINE_AA);
  cv::putText(img, "recall", {10, top + ph / 2}, font, 0.45, {0, 0, 0}, 1, cv::LINE_AA);
  cv::line(img, f.at(max_alarms_per_min, 0), f.at(max_alarms_per_min, 1), {0, 0, 200}, 1,
           cv::LINE_AA);
  std::vector<int> confirmations; // the curves, in increasing confirmations
  for (const auto& r : rows) confirmations.push_back(r.point.confirm_collision);
  std::sort(confirmations.begin(), confirmations.end());
  confirmations.erase(std::unique(confirmations.begin(), confirmations.end()), confirmations.end());
  const int nc = int(confirmations.size());
  for (int c = 0; c < nc; ++c) {
    std::vector<cv::Point> pts;
    for (const auto& r : rows)
      if (r.point.confirm_collision == confirmations[std::size_t(c)])
        pts.push_back(f.at(r.detection.false_alarms_per_min(), r.detection.recall()));
    const double h = double(c) / double(nc);
    const cv::Scalar colour(255 * h, 60 + 120 * (1 - h), 255 * (1 - h));
    cv::polylines(img, pts, false, colour, 2, cv::LINE_AA);
    std::snprintf(b, sizeof b, "confirm %d", confirmations[std::size_t(c)]);
    cv::putText(img, b, {left + pw + 20, top + 20 + 22 * c}, font, 0.45, colour, 1, cv::LINE_AA);
  }
  if (chosen && *chosen < rows.size()) {
    const auto& r = rows[*chosen];
    cv::circle(img, f.at(r.detection.false_alarms_per_min(), r.detection.recall()), 7, {0, 0, 0}, 2,
               cv::LINE_AA);
  }
  return img;
}

} // namespace cacc::plot
