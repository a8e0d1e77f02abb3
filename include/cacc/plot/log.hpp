#pragma once
/// \file
/// Pictures people would rather see than read: a torque log's joints over time, labelled periods
/// shaded (OpenCV drawing).
#include "cacc/eval/detection.hpp"
#include "cacc/image/io.hpp"
#include "cacc/io/log_file.hpp"
#include "cacc/plot/axis.hpp"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <span>
#include <string>
#include <vector>

namespace cacc::plot {

/// Background colours of the classes (RGB): none, Contact, Collision, Contact+Collision.
inline const cv::Scalar class_shade[4] = {
    {255, 255, 255}, {200, 235, 200}, {250, 190, 190}, {220, 190, 240}};
inline const char* const class_label[4] = {"No Contact", "Contact", "Collision",
                                           "Contact+Collision"};

namespace detail {
/// Labelled ticks in seconds along y = `at`, at round numbers (about 12 of them).
template <class X>
void time_axis(cv::Mat& img, double t0, double t1, X&& xpix, int at) {
  const auto t = nice_ticks(t0, t1, 12);
  const double step = t.size() > 1 ? t[1] - t[0] : 1;
  for (double s : t) {
    const std::string text = tick_label(s, step) + " s";
    int base = 0;
    const cv::Size sz = cv::getTextSize(text, cv::FONT_HERSHEY_SIMPLEX, 0.45, 1, &base);
    cv::line(img, {xpix(s), at}, {xpix(s), at + 6}, axis_ink, 1);
    cv::putText(img, text, {xpix(s) - sz.width / 2, at + 22}, cv::FONT_HERSHEY_SIMPLEX, 0.45,
                axis_ink, 1, cv::LINE_AA);
  }
}
/// Vertical gridlines over [y0, y1] at time_axis's ticks.
template <class X>
void time_grid(cv::Mat& img, double t0, double t1, X&& xpix, int y0, int y1) {
  for (double s : nice_ticks(t0, t1, 12))
    cv::line(img, {xpix(s), y0 + 1}, {xpix(s), y1 - 1}, grid_ink, 1);
}
/// The shades of the classes with their names, from (x, y).
inline void legend(cv::Mat& img, int x, int y, int first = 1, int last = 3) {
  for (int c = first; c <= last; ++c) {
    cv::rectangle(img, {x, y}, {x + 18, y + 18}, class_shade[c], cv::FILLED);
    cv::rectangle(img, {x, y}, {x + 18, y + 18}, {160, 160, 160}, 1);
    cv::putText(img, class_label[c], {x + 24, y + 15}, cv::FONT_HERSHEY_SIMPLEX, 0.45, {0, 0, 0}, 1,
                cv::LINE_AA);
    x += c == 2 ? 120 : 110;
  }
}
} // namespace detail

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
    // The curve spans [y0 + 2, y1 - 2]; the axis maps the same values there.
    auto ypix = [&](double v) { return y1 - int((v - lo) / (hi - lo) * (y1 - y0 - 4)) - 2; };
    detail::time_grid(img, t0, t1, xpix, y0, y1);
    y_axis(img, left, y0 + 2, left + pw, y1 - 2, lo, hi, panel_height >= 120 ? 4 : 2);
    std::vector<cv::Point> pts;
    const std::size_t step = std::max<std::size_t>(1, n / std::size_t(pw * 2));
    for (std::size_t i = 0; i < n; i += step)
      pts.emplace_back(xpix(double(log.time_ms[i]) / 1000), ypix(log.at(i, std::size_t(j))));
    cv::rectangle(img, {left, y0}, {left + pw, y1}, {160, 160, 160}, 1);
    cv::polylines(img, pts, false, {30, 60, 160}, 1, cv::LINE_AA);
    cv::putText(img, log.joint_names[std::size_t(j)] + " (Nm)", {left + 6, y0 + 16},
                cv::FONT_HERSHEY_SIMPLEX, 0.45, axis_ink, 1, cv::LINE_AA);
  }
  detail::time_axis(img, t0, t1, xpix, h - bottom);
  detail::legend(img, width - 520, 15);
  return img;
}

/// The timeline of a prediction: one joint's torque over [ms.front(), ms.back()] with the true
/// labels shaded behind it, then two strips, the true state and the predicted state per decision
/// point, and a dashed line at every labelled collision's onset. Returns an RGB image.
inline cv::Mat plot_timeline(const io::TorqueLog& log, std::size_t col,
                             const std::vector<std::int64_t>& ms,
                             const std::vector<std::uint8_t>& pred, const std::string& title,
                             int width = 1600) {
  const int left = 110, right = 20, top = 50, panel = 260, strip = 26, gap = 8;
  const int y_true = top + panel + gap, y_pred = y_true + strip + gap, axis = y_pred + strip;
  const int h = axis + 40;
  cv::Mat img(h, width, CV_8UC3, cv::Scalar(255, 255, 255));
  if (ms.empty()) return img;
  const double t0 = double(ms.front()) / 1000, t1 = double(ms.back() + 1) / 1000;
  const int pw = width - left - right;
  auto xpix = [&](double t) { return left + int((t - t0) / std::max(t1 - t0, 1e-9) * pw); };
  cv::putText(img, title, {left, 30}, cv::FONT_HERSHEY_SIMPLEX, 0.6, {0, 0, 0}, 1, cv::LINE_AA);
  const std::size_t i0 = log.index_at(ms.front()), i1 = log.index_at(ms.back()) + 1;
  const bool labelled = !log.label.empty();
  // Runs of equal class: true labels per sample, predictions per decision point.
  auto bands = [&](auto&& cls, std::size_t n, auto&& time, int y0, int y1, bool skip_none) {
    for (std::size_t i = 0; i < n;) {
      std::size_t k = i;
      while (k < n && cls(k) == cls(i)) ++k;
      if (!skip_none || cls(i) > 0)
        cv::rectangle(img, {xpix(time(i)), y0}, {xpix(time(k - 1) + 0.001), y1},
                      class_shade[cls(i) & 3], cv::FILLED);
      i = k;
    }
  };
  auto sample_time = [&](std::size_t i) { return double(log.time_ms[i0 + i]) / 1000; };
  auto sample_label = [&](std::size_t i) { return int(log.label[i0 + i]); };
  if (labelled) bands(sample_label, i1 - i0, sample_time, top, top + panel, true);
  double lo = 1e300, hi = -1e300;
  for (std::size_t i = i0; i < i1; ++i)
    lo = std::min(lo, log.at(i, col)), hi = std::max(hi, log.at(i, col));
  if (hi - lo < 1e-6) hi = lo + 1;
  auto ypix = [&](double v) { return top + panel - 2 - int((v - lo) / (hi - lo) * (panel - 4)); };
  detail::time_grid(img, t0, t1, xpix, top, top + panel);
  y_axis(img, left, top + 2, left + pw, top + panel - 2, lo, hi, 5);
  std::vector<cv::Point> pts;
  const std::size_t step = std::max<std::size_t>(1, (i1 - i0) / std::size_t(pw * 2));
  for (std::size_t i = i0; i < i1; i += step)
    pts.emplace_back(xpix(double(log.time_ms[i]) / 1000), ypix(log.at(i, col)));
  cv::polylines(img, pts, false, {30, 60, 160}, 1, cv::LINE_AA);
  cv::rectangle(img, {left, top}, {left + pw, top + panel}, {160, 160, 160}, 1);
  cv::putText(img, log.joint_names[col] + " (Nm)", {left + 6, top + 18}, cv::FONT_HERSHEY_SIMPLEX,
              0.5, axis_ink, 1, cv::LINE_AA);
  auto point_time = [&](std::size_t i) { return double(ms[i]) / 1000; };
  if (labelled) {
    auto point_label = [&](std::size_t i) { return int(log.label[log.index_at(ms[i])]); };
    bands(point_label, ms.size(), point_time, y_true, y_true + strip, false);
    // Collision onsets.
    for (std::size_t i = i0 + 1; i < i1; ++i)
      if (eval::is_collision(log.label[i]) && !eval::is_collision(log.label[i - 1])) {
        const int x = xpix(double(log.time_ms[i]) / 1000);
        for (int y = top; y < y_pred + strip; y += 8)
          cv::line(img, {x, y}, {x, y + 4}, {200, 0, 0}, 1);
      }
  }
  auto point_pred = [&](std::size_t i) { return int(pred[i]); };
  bands(point_pred, ms.size(), point_time, y_pred, y_pred + strip, false);
  for (int y : {y_true, y_pred})
    cv::rectangle(img, {left, y}, {left + pw, y + strip}, {160, 160, 160}, 1);
  cv::putText(img, "true", {5, y_true + 18}, cv::FONT_HERSHEY_SIMPLEX, 0.45, {0, 0, 0}, 1,
              cv::LINE_AA);
  cv::putText(img, "predicted", {5, y_pred + 18}, cv::FONT_HERSHEY_SIMPLEX, 0.45, {0, 0, 0}, 1,
              cv::LINE_AA);
  detail::time_axis(img, t0, t1, xpix, axis);
  detail::legend(img, width - 640, 15, 0, 3);
  return img;
}

/// The whole arm in the real-time loop: one panel per joint (torque, true labels shaded), then
/// two strips, the true arm state and the loop's debounced state per tick (`state`, as long as
/// the log), each labelled collision marked at its onset with its detection delay or "missed",
/// and each false alarm with a triangle under the state strip. Returns an RGB image.
inline cv::Mat plot_arm_timeline(const io::TorqueLog& log, std::span<const std::uint8_t> state,
                                 const eval::DetectionEvents& ev, const std::string& title,
                                 int width = 1600, int panel_height = 90) {
  const cv::Mat panels = plot_log(log, title, width, panel_height);
  const int left = 90, right = 20, top = 50, strip = 26, gap = 10;
  // plot_log's panels without its time axis (its last panel ends 12 pixels above the axis).
  const int panels_end = top + int(log.joints()) * panel_height - 10;
  const int y_true = panels_end + 6, y_state = y_true + strip + gap, axis = y_state + strip + 16;
  cv::Mat img(axis + 40, width, CV_8UC3, cv::Scalar(255, 255, 255));
  panels(cv::Rect(0, 0, width, panels_end)).copyTo(img(cv::Rect(0, 0, width, panels_end)));
  const std::size_t n = log.samples();
  if (n == 0 || state.size() != n) return img;
  const double t0 = double(log.time_ms.front()) / 1000, t1 = double(log.time_ms.back()) / 1000;
  const int pw = width - left - right;
  auto xpix = [&](double t) { return left + int((t - t0) / std::max(t1 - t0, 1e-9) * pw); };
  auto at = [&](std::size_t i) { return xpix(double(log.time_ms[i]) / 1000); };
  // Runs of one state; a collision is drawn darker and at least 3 pixels wide, so that a 20 ms
  // collision in a 5-minute log shows; a sensor fault (eval::fault_state) dark grey.
  auto bands = [&](auto&& cls, int y0) {
    for (int pass = 0; pass < 2; ++pass) // collisions last, over their neighbours
      for (std::size_t i = 0; i < n;) {
        std::size_t k = i;
        while (k < n && cls(k) == cls(i)) ++k;
        const bool fault = cls(i) == eval::fault_state;
        const bool collision = !fault && eval::is_collision(cls(i));
        if (cls(i) > 0 && collision == (pass == 1))
          cv::rectangle(img, {at(i), y0},
                        {std::max(at(k - 1), at(i) + (collision ? 2 : 1)), y0 + strip},
                        fault       ? cv::Scalar(90, 90, 90)
                        : collision ? cv::Scalar(220, 60, 60)
                                    : class_shade[cls(i) & 3],
                        cv::FILLED);
        i = k;
      }
    cv::rectangle(img, {left, y0}, {left + pw, y0 + strip}, {160, 160, 160}, 1);
  };
  if (!log.label.empty()) bands([&](std::size_t i) { return int(log.label[i]); }, y_true);
  bands([&](std::size_t i) { return int(state[i]); }, y_state);
  const auto font = cv::FONT_HERSHEY_SIMPLEX;
  cv::putText(img, "true", {5, y_true + 18}, font, 0.45, {0, 0, 0}, 1, cv::LINE_AA);
  cv::putText(img, "detected", {5, y_state + 18}, font, 0.45, {0, 0, 0}, 1, cv::LINE_AA);
  for (std::size_t c = 0; c < ev.collisions.size(); ++c) {
    const std::size_t b = ev.collisions[c].begin;
    const int x = at(b);
    for (int y = top; y < y_state + strip; y += 8)
      cv::line(img, {x, y}, {x, y + 4}, {200, 0, 0}, 1);
    const bool found = c < ev.detected_at.size() && ev.detected_at[c] >= 0;
    const std::string text =
        found ? std::to_string(log.time_ms[std::size_t(ev.detected_at[c])] - log.time_ms[b]) + " ms"
              : "missed";
    // Staggered in height, so that neighbouring collisions' labels do not overlap.
    cv::putText(img, text, {x + 3, top + 12 + int(c % 3) * 14}, font, 0.4,
                found ? cv::Scalar(160, 0, 0) : cv::Scalar(220, 0, 0), found ? 1 : 2, cv::LINE_AA);
  }
  for (std::size_t a : ev.alarms) {
    const int x = at(a), y = y_state + strip + 2;
    const std::vector<cv::Point> tri{{x, y}, {x - 5, y + 10}, {x + 5, y + 10}};
    cv::fillConvexPoly(img, tri, {200, 120, 0}, cv::LINE_AA);
  }
  cv::putText(img, "triangles: false alarms", {width - 220, axis + 34}, font, 0.4, {200, 120, 0}, 1,
              cv::LINE_AA);
  detail::time_axis(img, t0, t1, xpix, axis);
  return img;
}

} // namespace cacc::plot
