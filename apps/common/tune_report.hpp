#pragma once
// cacc-tune's final report: report.txt (every trial, the best, the time spent) and report.png
// (the objective per trial and the best so far).
#include "cacc/image/io.hpp"
#include "cacc/io/atomic.hpp"
#include "cacc/plot/axis.hpp"
#include "cacc/tune/search.hpp"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

namespace cacc::apps {

using TuneSummary = tune::SearchSummary;

inline std::string tune_summary_text(const TuneSummary& s) {
  std::string o;
  char b[512];
  int done = 0, failed = 0, rejected = 0;
  for (const auto& r : s.rows)
    done += r.status == "completed", failed += r.status == "failed",
        rejected += r.status == "rejected";
  std::snprintf(b, sizeof b,
                "trials=%zu completed=%d failed=%d rejected=%d\n"
                "wall_seconds=%.1f train_seconds=%.1f compile_seconds=%.1f compiled=%d\n",
                s.rows.size(), done, failed, rejected, s.wall_seconds, s.train_seconds,
                s.compile_seconds, s.compiled);
  o += b;
  // Training and compiling ran side by side: what one after the other would have taken, minus
  // what it took.
  std::snprintf(b, sizeof b, "overlap_saved_seconds=%.1f\n",
                std::max(0.0, s.train_seconds + s.compile_seconds - s.wall_seconds));
  o += b;
  for (const auto& n : s.notes) o += n + "\n";
  if (s.best_id >= 0) {
    const double v = s.objective == "val_loss" ? -s.best_objective : s.best_objective;
    std::snprintf(b, sizeof b, "best trial=%d %s=%.4f %s\n", s.best_id, s.objective.c_str(), v,
                  s.best_config.c_str());
    o += b;
    o += "best model=" + s.best_model + " header=" + s.best_header + "\n";
  }
  return o;
}

inline cv::Mat plot_tuning(const TuneSummary& s) {
  const int W = 900, H = 460, left = 80, top = 50, pw = 780, ph = 340;
  cv::Mat img(H, W, CV_8UC3, cv::Scalar(255, 255, 255));
  const bool loss = s.objective == "val_loss";
  std::vector<std::pair<int, double>> pts;
  for (const auto& r : s.rows)
    if (r.status == "completed") pts.push_back({r.id, loss ? -r.objective : r.objective});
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
  plot::y_axis(img, left, top, left + pw, top + ph, lo, hi, 5);
  if (last > 0) plot::x_axis(img, left, top, left + pw, top + ph, 0, double(last), 10, "", true);
  cv::rectangle(img, {left, top}, {left + pw, top + ph}, {150, 150, 150}, 1);
  const std::string title = "cacc-tune (" + s.optimiser + "): " + s.objective + " per trial";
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

inline void write_tune_report(const std::string& dir, const TuneSummary& s) {
  io::write_text_atomically(dir + "/report.txt", [&](std::ostream& os) {
    os << tune_summary_text(s) << "\n";
    char b[256];
    std::snprintf(b, sizeof b, "%-5s %-10s %6s %10s %9s %9s %10s  %s\n", "trial", "status",
                  "epochs", s.objective.c_str(), "train_s", "compile_s", "latency_us", "config");
    os << b;
    for (const auto& r : s.rows) {
      const double v = s.objective == "val_loss" ? -r.objective : r.objective;
      std::snprintf(b, sizeof b, "%-5d %-10s %6d %10.4f %9.1f %9.1f %10.1f  ", r.id,
                    r.status.c_str(), r.epochs, v, r.train_seconds, r.compile_seconds,
                    r.latency_us);
      os << b << r.config;
      if (r.bracket >= 0) os << " (bracket " << r.bracket << " round " << r.round << ")";
      os << "\n";
    }
  });
  image::write_png(dir + "/report.png", plot_tuning(s));
}

} // namespace cacc::apps
