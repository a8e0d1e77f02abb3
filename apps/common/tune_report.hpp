#pragma once
// cacc-tune's final report: report.txt (every trial, the best, the time spent) and report.png
// (the objective per trial and the best so far).
#include "cacc/image/io.hpp"
#include "cacc/io/atomic.hpp"
#include "cacc/plot/trials.hpp"
#include "cacc/tune/search.hpp"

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

/// report.png: the objective of every completed trial and the best so far (plot/trials.hpp).
inline cv::Mat plot_tuning(const TuneSummary& s) {
  const bool loss = s.objective == "val_loss";
  std::vector<std::pair<int, double>> pts;
  for (const auto& r : s.rows)
    if (r.status == "completed") pts.push_back({r.id, loss ? -r.objective : r.objective});
  return plot::plot_trials(pts, loss,
                           "cacc-tune (" + s.optimiser + "): " + s.objective + " per trial");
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
