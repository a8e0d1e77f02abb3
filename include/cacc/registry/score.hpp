#pragma once
/// \file
/// Scoring a model on many labelled logs at once (cacc-replay --logs): each log through the
/// model's loop, as cacc-replay runs one, its detection scored by the same rules, and the
/// detections pooled (collisions, found, false alarms and minutes summed; the delays of every
/// found collision together, so the median and p95 are over all of them, not a mean of means).
#include "cacc/core/error.hpp"
#include "cacc/eval/detection.hpp"
#include "cacc/realtime/calibrate.hpp"
#include "cacc/registry/loops.hpp"

#include <cstdint>
#include <cstdio>
#include <string>
#include <vector>

namespace cacc::registry {

/// One log's figures.
struct LogScore {
  std::string log;
  std::size_t ticks = 0;
  long fault_ticks = 0; ///< ticks with a sensor fault in a window (state 255)
  eval::Detection detection;
};

/// Every log's figures and their pool.
struct PooledScore {
  std::vector<LogScore> logs;
  eval::Detection pooled;
};

/// Runs the logs at `paths` through `loop` under `cfg`: `read(path)` gives a log as the loop
/// takes it (ModelLoop::joints_of); each must be labelled and hold a window (refused naming it,
/// before any is run: all are read first). Collision runs at most `merge_gap_ms` apart count as
/// one (eval::merge_collision_gaps). Progress on `progress` (null: none).
template <class Read>
PooledScore score_logs(const ModelLoop& loop, const rt::StreamConfig& cfg,
                       const std::vector<std::string>& paths, Read&& read,
                       std::int64_t merge_gap_ms = 0, std::FILE* progress = stderr) {
  if (paths.empty()) throw Error("--logs: no logs");
  std::vector<TorqueLog> logs;
  for (const auto& p : paths) {
    logs.push_back(read(p));
    loop.check_labelled(logs.back(), p, "scoring");
    logs.back().label =
        eval::merge_collision_gaps(logs.back().label, logs.back().time_ms, merge_gap_ms);
  }
  const auto rules = rt::detection_rules(loop.spec().period_ms, cfg.hold_ticks);
  PooledScore s;
  for (std::size_t i = 0; i < logs.size(); ++i) {
    if (progress) std::fprintf(progress, "\r  replaying %zu/%zu logs", i + 1, logs.size());
    const LoopRun r = loop.run(logs[i], loop.members, cfg, false);
    LogScore one{paths[i], logs[i].samples(), r.fault_ticks,
                 eval::detect(logs[i].time_ms, logs[i].label, r.state, rules)};
    s.pooled += one.detection;
    s.logs.push_back(std::move(one));
  }
  if (progress) std::fprintf(progress, "\n");
  return s;
}

} // namespace cacc::registry
