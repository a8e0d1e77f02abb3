#pragma once
// What cacc-predict says about its predictions, as text (summary.txt, the terminal) and as its
// --json report: the counts and accuracy, the per-prediction latency, the collisions found in a
// log (by its windows, or by the loop) and the loop's arm state. Messages only: the figures come
// from the library (cacc/eval/predictions.hpp, cacc/eval/detection.hpp).
#include "common/json_report.hpp"

#include "cacc/eval/detection.hpp"
#include "cacc/eval/predictions.hpp"

#include <cstdio>
#include <sstream>
#include <string>
#include <vector>

namespace cacc::apps {

/// "predictions: N", a line per class, and with true classes "accuracy: A (R of K labelled)".
inline std::string prediction_summary(const std::vector<eval::Prediction>& rows,
                                      const std::vector<std::string>& classes) {
  const eval::PredictionCounts s(rows, classes.size());
  std::ostringstream os;
  os << "predictions: " << s.predictions << "\n";
  for (std::size_t c = 0; c < classes.size(); ++c)
    os << "  " << classes[c] << ": " << s.count[c] << "\n";
  if (s.known) {
    char buf[64];
    std::snprintf(buf, sizeof buf, "%.4f", s.accuracy());
    os << "accuracy: " << buf << " (" << s.right << " of " << s.known << " labelled)\n";
  }
  return os.str();
}

/// The summary's figures under the report's root: predictions, counts per class, and with true
/// classes the accuracy and how many were labelled.
inline void put_prediction_summary(JsonReport& j, const std::vector<eval::Prediction>& rows,
                                   const std::vector<std::string>& classes) {
  const eval::PredictionCounts s(rows, classes.size());
  j.put("/predictions", s.predictions);
  for (std::size_t c = 0; c < classes.size(); ++c)
    j.put("/counts/" + json_key(classes[c]), s.count[c]);
  j.put("/labelled", s.known);
  if (s.known)
    j.put("/accuracy", s.accuracy());
  else
    j.put_null("/accuracy");
}

/// "first F ms, following median M ms, max X ms" of per-prediction wall times (us).
inline std::string latency_text(const std::vector<double>& us) {
  if (us.empty()) return "no predictions";
  const auto f = eval::timing_figures(us);
  char buf[160];
  if (us.size() == 1)
    std::snprintf(buf, sizeof buf, "first %.3f ms", f.first);
  else
    std::snprintf(buf, sizeof buf, "first %.3f ms, following median %.3f ms, max %.3f ms", f.first,
                  f.following_median, f.following_max);
  return buf;
}

/// The same under `at`: first, following_median, following_max (ms).
inline void put_latency_ms(JsonReport& j, const std::string& at, const std::vector<double>& us) {
  if (us.empty()) return;
  const auto f = eval::timing_figures(us);
  j.put(at + "/first", f.first);
  j.put(at + "/following_median", f.following_median);
  j.put(at + "/following_max", f.following_max);
}

/// "collision N at T ms (D ms long): detected by the window of W ms, delay X ms" (or "missed")
/// per collision a log's windows were scored on, and the same under /collisions.
inline std::string window_hit_lines(const std::vector<eval::WindowHit>& hits, JsonReport& j) {
  std::ostringstream out;
  for (std::size_t n = 0; n < hits.size(); ++n) {
    const eval::WindowHit& h = hits[n];
    const std::string at = "/collisions/" + std::to_string(n);
    j.put(at + "/time_ms", h.onset_ms), j.put(at + "/duration_ms", h.duration_ms);
    j.put(at + "/detected", h.window_ms.has_value());
    if (h.window_ms) j.put(at + "/window_ms", *h.window_ms), j.put(at + "/delay_ms", h.delay_ms());
    out << "collision " << n + 1 << " at " << h.onset_ms << " ms (" << h.duration_ms
        << " ms long): ";
    if (h.window_ms)
      out << "detected by the window of " << *h.window_ms << " ms, delay " << h.delay_ms()
          << " ms\n";
    else
      out << "missed\n";
  }
  if (hits.empty()) out << "no labelled collision starts in the range\n";
  return out.str();
}

/// "collision N at T ms (D ms long): detected, delay X ms" (or "missed") per collision of the
/// loop's run over a log, the same under /collisions, and the false alarms under
/// /false_alarms_ms.
inline std::string loop_collision_lines(const eval::DetectionEvents& ev,
                                        const std::vector<std::int64_t>& time_ms, int period_ms,
                                        JsonReport& j) {
  std::ostringstream out;
  for (std::size_t c = 0; c < ev.collisions.size(); ++c) {
    const auto& ep = ev.collisions[c];
    const std::string at = "/collisions/" + std::to_string(c);
    const auto onset = time_ms[ep.begin];
    const auto length = eval::duration_ms(ep, time_ms, period_ms);
    j.put(at + "/time_ms", onset), j.put(at + "/duration_ms", length);
    j.put(at + "/detected", ev.detected_at[c] >= 0);
    out << "collision " << c + 1 << " at " << onset << " ms (" << length << " ms long): ";
    if (ev.detected_at[c] >= 0) {
      const auto delay = time_ms[std::size_t(ev.detected_at[c])] - onset;
      j.put(at + "/delay_ms", delay);
      out << "detected, delay " << delay << " ms\n";
    } else {
      out << "missed\n";
    }
  }
  for (std::size_t a = 0; a < ev.alarms.size(); ++a)
    j.put("/false_alarms_ms/" + std::to_string(a), time_ms[ev.alarms[a]]);
  return out.str();
}

/// "predictions: N ticks of arm state", a line per state, and with labels the per-tick accuracy.
inline std::string state_lines(const eval::StateCounts& s, JsonReport& j) {
  std::ostringstream out;
  out << "predictions: " << s.ticks << " ticks of arm state\n";
  const char* names[3] = {"No Contact", "Contact", "Collision"};
  for (int c = 0; c < 3; ++c) out << "  " << names[c] << ": " << s.count[c] << "\n";
  if (s.fault) out << "  Sensor fault: " << s.fault << "\n"; // (no measurement on those ticks)
  for (int c = 0; c < 3; ++c) j.put(std::string("/counts/") + names[c], s.count[c]);
  j.put("/labels", s.labelled);
  if (s.labelled) {
    char b[128];
    std::snprintf(b, sizeof b, "accuracy: %.4f (the arm state against the label, per tick)\n",
                  s.accuracy());
    out << b;
    j.put("/accuracy", s.accuracy());
  }
  return out.str();
}

} // namespace cacc::apps
