#pragma once
/// \file
/// Axes for the PNG plots: tick positions at round numbers, their labels and light gridlines.
///
/// nice_ticks is matplotlib's MaxNLocator (lib/matplotlib/ticker.py, 3.6; steps 1, 2, 2.5, 5, 10
/// as its AutoLocator, at least 2 ticks, autolimit mode "data"), rewritten here because OpenCV
/// draws but has no axes and nothing else in the dependencies places ticks; tests compare it with
/// matplotlib's positions (tests/reference/nice_ticks.csv).
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

namespace cacc::plot {

namespace detail {
/// Largest n with n * step <= x (and smallest with >=), allowing float slop as matplotlib's
/// _Edge_integer does: more when the values sit on a large offset.
struct EdgeInteger {
  double step, offset;
  bool close_to(double ms, double edge) const {
    double tol = 1e-10;
    if (offset > 0)
      tol = std::min(0.4999, std::max(1e-10, std::pow(10.0, std::log10(offset / step) - 12)));
    return std::abs(ms - edge) < tol;
  }
  /// Python's float divmod for a positive divisor (its rounding, so that edges agree).
  void divmod(double x, double& d, double& m) const {
    m = std::fmod(x, step);
    double div = (x - m) / step;
    if (m != 0 && m < 0) m += step, div -= 1;
    d = std::floor(div);
    if (div - d > 0.5) d += 1;
  }
  double le(double x) const {
    double d, m;
    divmod(x, d, m);
    return close_to(m / step, 1) ? d + 1 : d;
  }
  double ge(double x) const {
    double d, m;
    divmod(x, d, m);
    return close_to(m / step, 0) ? d : d + 1;
  }
};
} // namespace detail

/// Round-number tick positions inside [vmin, vmax], about `nbins` intervals apart; `integer`:
/// whole numbers only (epochs). An empty or non-finite range gives its one value, or nothing.
inline std::vector<double> nice_ticks(double vmin, double vmax, int nbins = 5,
                                      bool integer = false) {
  if (!std::isfinite(vmin) || !std::isfinite(vmax)) return {};
  if (vmax < vmin) std::swap(vmin, vmax);
  if (vmax - vmin <= 1e-14 * std::max(1.0, std::abs(vmax))) return {vmin};
  nbins = std::max(1, nbins);
  // scale_range: the decade of a step, and an offset when the range sits far from zero.
  const double dv = vmax - vmin, meanv = (vmax + vmin) / 2;
  const double offset =
      std::abs(meanv) / dv < 100
          ? 0.0
          : std::copysign(std::pow(10.0, std::floor(std::log10(std::abs(meanv)))), meanv);
  const double scale = std::pow(10.0, std::floor(std::log10(dv / nbins)));
  const double lo = vmin - offset, hi = vmax - offset, raw_step = (hi - lo) / nbins;
  // The staircase of steps: 0.1 x (1, 2, 2.5, 5), 1, 2, 2.5, 5, 10, 20, times the scale.
  std::vector<double> steps;
  for (double s : {0.1, 0.2, 0.25, 0.5, 1.0, 2.0, 2.5, 5.0, 10.0, 20.0}) {
    const double v = s * scale;
    if (!integer || v < 1 || std::abs(v - std::round(v)) < 0.001) steps.push_back(v);
  }
  std::size_t istep = 0;
  while (istep + 1 < steps.size() && steps[istep] < raw_step) ++istep;
  std::vector<double> ticks;
  for (std::size_t k = istep + 1; k-- > 0;) {
    double step = steps[k];
    if (integer && std::floor(hi) - std::ceil(lo) >= 1) step = std::max(1.0, step);
    const double best = std::floor(lo / step) * step;
    const detail::EdgeInteger edge{step, std::abs(offset)};
    const double low = edge.le(lo - best), high = edge.ge(hi - best);
    ticks.clear();
    int shown = 0;
    for (double n = low; n <= high; n += 1) {
      const double t = n * step + best;
      ticks.push_back(t);
      shown += t <= hi && t >= lo;
    }
    if (shown >= 2) break;
  }
  std::vector<double> out;
  const double slop = 1e-12 * dv;
  for (double t : ticks)
    if (t + offset >= vmin - slop && t + offset <= vmax + slop) out.push_back(t + offset);
  return out;
}

/// A tick's label with as many decimals as the step between ticks needs ("0.25", "1000.2");
/// very large or small values in %g ("2e-06").
inline std::string tick_label(double v, double step) {
  if (std::abs(v) < std::abs(step) * 1e-9) v = 0; // -0 and float dust at zero
  char b[48];
  if (std::abs(v) >= 1e6 || (v != 0 && std::abs(v) < 1e-4)) {
    std::snprintf(b, sizeof b, "%.3g", v);
    return b;
  }
  int decimals = 0;
  for (double s = std::abs(step);
       decimals < 8 && std::abs(s - std::round(s)) > 1e-6 * std::max(1.0, s); s *= 10)
    ++decimals;
  std::snprintf(b, sizeof b, "%.*f", decimals, v);
  return b;
}

/// The colours of the axes: labels, frame, gridlines (RGB).
inline const cv::Scalar axis_ink{0, 0, 0}, grid_ink{225, 225, 225};

/// Horizontal gridlines and labelled ticks on the left of the panel [x0, x1] x [y0, y1] for values
/// lo (bottom) .. hi (top); `unit` is appended to the labels.
inline void y_axis(cv::Mat& img, int x0, int y0, int x1, int y1, double lo, double hi,
                   int nbins = 4, const std::string& unit = "") {
  const auto t = nice_ticks(lo, hi, nbins);
  const double step = t.size() > 1 ? t[1] - t[0] : std::abs(hi - lo);
  for (double v : t) {
    const int y = y1 - int(std::lround((v - lo) / (hi - lo) * (y1 - y0)));
    cv::line(img, {x0 + 1, y}, {x1 - 1, y}, grid_ink, 1);
    cv::line(img, {x0 - 4, y}, {x0, y}, axis_ink, 1);
    const std::string s = tick_label(v, step) + unit;
    int base = 0;
    const cv::Size sz = cv::getTextSize(s, cv::FONT_HERSHEY_SIMPLEX, 0.38, 1, &base);
    cv::putText(img, s, {x0 - 7 - sz.width, y + sz.height / 2}, cv::FONT_HERSHEY_SIMPLEX, 0.38,
                axis_ink, 1, cv::LINE_AA);
  }
}

/// Vertical gridlines over [y0, y1] and labelled ticks below y1 for values lo (x0) .. hi (x1).
inline void x_axis(cv::Mat& img, int x0, int y0, int x1, int y1, double lo, double hi,
                   int nbins = 8, const std::string& unit = "", bool integer = false) {
  const auto t = nice_ticks(lo, hi, nbins, integer);
  const double step = t.size() > 1 ? t[1] - t[0] : 1;
  for (double v : t) {
    const int x = x0 + int(std::lround((v - lo) / (hi > lo ? hi - lo : 1) * (x1 - x0)));
    cv::line(img, {x, y0 + 1}, {x, y1 - 1}, grid_ink, 1);
    cv::line(img, {x, y1}, {x, y1 + 4}, axis_ink, 1);
    const std::string s = tick_label(v, step) + unit;
    int base = 0;
    const cv::Size sz = cv::getTextSize(s, cv::FONT_HERSHEY_SIMPLEX, 0.38, 1, &base);
    cv::putText(img, s, {x - sz.width / 2, y1 + 8 + sz.height}, cv::FONT_HERSHEY_SIMPLEX, 0.38,
                axis_ink, 1, cv::LINE_AA);
  }
}

} // namespace cacc::plot
