#pragma once
// The lines every program that runs the real-time loop prints (cacc-replay, cacc-predict,
// cacc-calibrate): sensor faults and detection.
#include "cacc/core/torque_log.hpp"
#include "cacc/eval/detection.hpp"
#include "cacc/realtime/replay.hpp"
#include "cacc/registry/score.hpp"

#include <cstdint>
#include <cstdio>
#include <string>

namespace cacc::apps {

/// "sensor_fault_ticks=N first_ms=T" (T: the first faulty tick's time_ms, -1: none).
inline std::string fault_line(const rt::ReplayRun& r, const TorqueLog& log) {
  std::int64_t first = -1;
  for (std::size_t i = 0; i < r.fault.size() && first < 0; ++i)
    if (r.fault[i]) first = log.time_ms[i];
  return "sensor_fault_ticks=" + std::to_string(r.fault_ticks) +
         " first_ms=" + std::to_string(first) + "\n";
}

/// "detection_delay_ms median=M p95=P", "collision_recall=R", "false_alarms_per_min=F", each as
/// prefix + line + suffix; with `counts`, then "collisions=C found=N false_alarms=A minutes=M".
inline std::string detection_lines(const eval::Detection& d, const std::string& prefix = {},
                                   const std::string& suffix = {}, bool counts = true) {
  char b[512];
  std::snprintf(b, sizeof b,
                "%sdetection_delay_ms median=%.1f p95=%.1f%s\n%scollision_recall=%.4f%s\n"
                "%sfalse_alarms_per_min=%.3f%s\n",
                prefix.c_str(), d.delay_median(), d.delay_p95(), suffix.c_str(), prefix.c_str(),
                d.recall(), suffix.c_str(), prefix.c_str(), d.false_alarms_per_min(),
                suffix.c_str());
  std::string s = b;
  if (counts) {
    std::snprintf(b, sizeof b, "collisions=%zu found=%zu false_alarms=%zu minutes=%.3f\n",
                  d.collisions, d.found(), d.alarms, d.minutes);
    s += b;
  }
  return s;
}

/// The lines of cacc-replay --logs: one "log=PATH ticks=N collisions=C found=F false_alarms=A
/// minutes=M collision_recall=R false_alarms_per_min=X delay_median_ms=D delay_p95_ms=P
/// sensor_fault_ticks=S" line a log, then "logs=N" and the pooled detection_lines.
inline std::string pooled_lines(const registry::PooledScore& s) {
  std::string out;
  char b[1024];
  for (const auto& l : s.logs) {
    const auto& d = l.detection;
    std::snprintf(b, sizeof b,
                  "log=%s ticks=%zu collisions=%zu found=%zu false_alarms=%zu minutes=%.3f "
                  "collision_recall=%.4f false_alarms_per_min=%.3f delay_median_ms=%.1f "
                  "delay_p95_ms=%.1f sensor_fault_ticks=%ld\n",
                  l.log.c_str(), l.ticks, d.collisions, d.found(), d.alarms, d.minutes, d.recall(),
                  d.false_alarms_per_min(), d.delay_median(), d.delay_p95(), l.fault_ticks);
    out += b;
  }
  return out + "logs=" + std::to_string(s.logs.size()) + "\n" + detection_lines(s.pooled);
}

} // namespace cacc::apps
