#pragma once
/// \file
/// Pictures people would rather see than read: a torque log's joints over time, labelled periods
/// shaded (OpenCV drawing).
#include "cacc/image/io.hpp"
#include "cacc/io/log_file.hpp"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

namespace cacc::image {

/// Background colours of the classes (RGB): none, Contact, Collision, Contact+Collision.
inline const cv::Scalar class_shade[4] = {
    {255, 255, 255}, {200, 235, 200}, {250, 190, 190}, {220, 190, 240}};
inline const char* const class_label[4] = {"No Contact", "Contact", "Collision",
                                           "Contact+Collision"};

/// One panel per joint, stacked; labelled periods shaded; returns an RGB image.
inline cv::Mat plot_log(const io::TorqueLog& log, const std::string& title, int width = 1600,
                        int panel_height = 150) {
  const int left = 90, right = 20, top = 50, bottom = 50, J = int(log.joints());
  const int h = top + bottom + J * panel_height;
  cv::Mat img(h, width, CV_8UC3, cv::Scalar(255, 255, 255));
  const std::size_t n = log.samples();
  const double t0 = double(log.time_ms.front()) / 1000, t1 = double(log.time_ms.back()) / 1000;
  const int pw = width - left - right;
  auto xpix = [&](double t) { return left + int((t - t0) / std::max(t1 - t0, 1e-9) * pw); };
  cv::putText(img, title, {left, 30}, cv::FONT_HERSHEY_SIMPLEX, 0.7, {0, 0, 0}, 2, cv::LINE_AA);
  for (int j = 0; j < J; ++j) {
    const int y0 = top + j * panel_height, y1 = y0 + panel_height - 12;
    if (!log.label.empty()) {
      std::size_t i = 0;
      while (i < n) {
        std::size_t k = i;
        while (k < n && log.label[k] == log.label[i]) ++k;
        if (log.label[i] > 0)
          cv::rectangle(img, {xpix(double(log.time_ms[i]) / 1000), y0},
                        {xpix(double(log.time_ms[k - 1]) / 1000) + 1, y1},
                        class_shade[log.label[i] & 3], cv::FILLED);
        i = k;
      }
    }
    double lo = 1e300, hi = -1e300;
    for (std::size_t i = 0; i < n; ++i)
      lo = std::min(lo, log.at(i, std::size_t(j))), hi = std::max(hi, log.at(i, std::size_t(j)));
    if (hi - lo < 1e-6) hi = lo + 1;
    auto ypix = [&](double v) { return y1 - int((v - lo) / (hi - lo) * (y1 - y0 - 4)) - 2; };
    std::vector<cv::Point> pts;
    const std::size_t step = std::max<std::size_t>(1, n / std::size_t(pw * 2));
    for (std::size_t i = 0; i < n; i += step)
      pts.emplace_back(xpix(double(log.time_ms[i]) / 1000), ypix(log.at(i, std::size_t(j))));
    cv::rectangle(img, {left, y0}, {left + pw, y1}, {160, 160, 160}, 1);
    cv::polylines(img, pts, false, {30, 60, 160}, 1, cv::LINE_AA);
    char buf[64];
    std::snprintf(buf, sizeof buf, "%s", log.joint_names[std::size_t(j)].c_str());
    cv::putText(img, buf, {5, y0 + 20}, cv::FONT_HERSHEY_SIMPLEX, 0.45, {0, 0, 0}, 1, cv::LINE_AA);
    std::snprintf(buf, sizeof buf, "%.1f Nm", hi);
    cv::putText(img, buf, {5, y0 + 40}, cv::FONT_HERSHEY_SIMPLEX, 0.4, {90, 90, 90}, 1,
                cv::LINE_AA);
    std::snprintf(buf, sizeof buf, "%.1f Nm", lo);
    cv::putText(img, buf, {5, y1 - 2}, cv::FONT_HERSHEY_SIMPLEX, 0.4, {90, 90, 90}, 1, cv::LINE_AA);
  }
  for (int s = int(std::ceil(t0)); s <= int(t1); s += std::max(1, int((t1 - t0) / 15))) {
    cv::line(img, {xpix(s), h - bottom}, {xpix(s), h - bottom + 6}, {0, 0, 0}, 1);
    cv::putText(img, std::to_string(s) + " s", {xpix(s) - 12, h - bottom + 22},
                cv::FONT_HERSHEY_SIMPLEX, 0.45, {0, 0, 0}, 1, cv::LINE_AA);
  }
  int lx = width - 520;
  for (int c = 1; c < 4; ++c) {
    cv::rectangle(img, {lx, 15}, {lx + 18, 33}, class_shade[c], cv::FILLED);
    cv::putText(img, class_label[c], {lx + 24, 30}, cv::FONT_HERSHEY_SIMPLEX, 0.45, {0, 0, 0}, 1,
                cv::LINE_AA);
    lx += c == 2 ? 120 : 110;
  }
  return img;
}

} // namespace cacc::image
