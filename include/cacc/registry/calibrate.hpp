#pragma once
/// \file
/// Choosing a model's operating point on labelled logs it was not trained on (cacc-calibrate,
/// cacc-train --validation-logs): each log runs once through the model's loop with plain argmax
/// (registry/loops.hpp), every candidate (Collision probability x confirmations) is replayed
/// from that record (rt::sweep) and scored with cacc-replay's detection rules, and the best
/// candidate within the limits is chosen.
///
/// The delay limit follows the data unless one is given (rt::choose_fastest).
#include "cacc/core/error.hpp"
#include "cacc/realtime/calibrate.hpp"
#include "cacc/registry/loops.hpp"

#include <cstdio>
#include <optional>
#include <vector>

namespace cacc::registry {

/// The candidates: thresholds close to 1 matter (a well-trained softmax puts most collisions
/// above 0.99), and confirmations of 1 to 24 windows.
inline constexpr float calibration_thresholds[] = {0.0f,  0.5f,  0.6f,  0.7f,   0.8f,   0.9f,
                                                   0.95f, 0.98f, 0.99f, 0.995f, 0.998f, 0.999f};
inline constexpr int calibration_confirmations[] = {1, 2, 3, 5, 8, 12, 16, 24};

struct Calibration {
  std::vector<rt::SweepRow> rows;    ///< every candidate, pooled over the logs
  std::optional<std::size_t> chosen; ///< none: no candidate meets the limits
  std::vector<long> fault_ticks;     ///< per log: ticks classified over held (faulty) values
};

/// The sweep of `loop`'s model over `logs` (each already as the loop takes it: joints_of,
/// check_labelled) from operating point `base`, and the candidate chosen within
/// `max_alarms_per_min` and `max_delay_ms` (none: the delay follows the data, choose_fastest).
/// Progress on `progress` (null: none). Throws when the logs hold no labelled collision.
inline Calibration calibrate(const ModelLoop& loop, const std::vector<TorqueLog>& logs,
                             const rt::OperatingPoint& base, double max_alarms_per_min,
                             std::optional<double> max_delay_ms, std::FILE* progress = stderr) {
  rt::StreamConfig cfg = loop.config();
  cfg.collision_probability = 0; // plain argmax: the candidates are replayed from the record
  std::vector<LoopRun> runs;
  std::vector<rt::LoopTrace> traces;
  Calibration c;
  for (std::size_t i = 0; i < logs.size(); ++i) {
    if (progress) std::fprintf(progress, "\r  replaying %zu/%zu logs", i + 1, logs.size());
    runs.push_back(loop.run(logs[i], loop.members, cfg, false));
    c.fault_ticks.push_back(runs.back().fault_ticks);
  }
  if (progress) std::fprintf(progress, "\n");
  for (std::size_t i = 0; i < logs.size(); ++i)
    traces.push_back(
        {logs[i].time_ms, logs[i].label, runs[i].cls, runs[i].p_collision, loop.spec().period_ms});
  c.rows = rt::sweep(traces, calibration_thresholds, calibration_confirmations, base);
  if (c.rows.empty() || c.rows.front().detection.collisions == 0)
    throw Error("the logs hold no labelled collision: nothing to calibrate on");
  c.chosen = max_delay_ms ? rt::choose(c.rows, max_alarms_per_min, *max_delay_ms)
                          : rt::choose_fastest(c.rows, max_alarms_per_min);
  return c;
}

/// Chooses the operating point of the model file at `path` on `logs` (files `paths`: labelled,
/// of the model's joints, matched by id) within `max_alarms_per_min` (the delay following the
/// data) and writes it into the model file (atomically, every member of an ensemble). Throws,
/// naming the files, when no candidate meets the limit (the model is left as it was).
inline Calibration calibrate_model_file(const std::string& path, std::vector<TorqueLog> logs,
                                        const std::vector<std::string>& paths,
                                        double max_alarms_per_min, std::FILE* progress = stderr) {
  const ModelLoop loop = loop_for(path);
  for (std::size_t i = 0; i < logs.size(); ++i) {
    logs[i] = loop.joints_of(std::move(logs[i]), paths.at(i));
    loop.check_labelled(logs[i], paths[i], "calibration");
  }
  Calibration c = calibrate(loop, logs, loop.recipe.operating_point.value_or(rt::OperatingPoint{}),
                            max_alarms_per_min, std::nullopt, progress);
  if (!c.chosen)
    throw Error(path + ": no operating point finds a collision of the validation logs at " +
                "most " + dsp::number_str(max_alarms_per_min) + " false alarms a minute");
  ModelRecipe calibrated = loop.recipe;
  calibrated.operating_point = c.rows[*c.chosen].point;
  io::save_model(path, loop.topology, loop.model,
                 with_recipe(loop.model.info.metadata, calibrated));
  return c;
}

} // namespace cacc::registry
