#pragma once
/// \file
/// Windows of a torque log, as the thesis cut them: the window for millisecond ms holds the samples
/// with time_ms in [ms - lead, ms - lead + length) (lead 50, length 100: centred on ms, as
/// read_data.create_predict_images did). Its label is the label of the sample at ms (the decision
/// point; docs/dataset-format.md).
#include "cacc/core/error.hpp"
#include "cacc/core/parse.hpp"
#include "cacc/dsp/window_spec.hpp"
#include "cacc/io/log_file.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <span>
#include <string>
#include <type_traits>
#include <vector>

namespace cacc::data {

// WindowSpec and its rules (window_ms, window_period_ms, window_spec_at, the rate strings) are
// dsp's (dsp/window_spec.hpp: the real-time loop and the recipe need them without the log file);
// data's names for them stay.
using dsp::no_window_rate, dsp::number_str, dsp::rate_str, dsp::window_ms, dsp::window_period_ms,
    dsp::window_spec_at, dsp::WindowSpec;

/// Copies the window of column `col` for millisecond `ms` into out (spec.length values).
/// Throws when the log does not hold the whole window.
inline void window_at(const io::TorqueLog& log, std::size_t col, std::int64_t ms,
                      const WindowSpec& spec, std::span<double> out) {
  const std::int64_t t0 = ms - spec.lead_ms(), t1 = ms + spec.tail_ms();
  const std::size_t first = log.index_at(t0);
  if (t0 < log.time_ms.front() || first + std::size_t(spec.length) > log.samples() ||
      log.time_ms[first] != t0 || log.time_ms[first + std::size_t(spec.length) - 1] != t1)
    throw Error("the window for " + std::to_string(ms) + " ms needs samples from " +
                std::to_string(t0) + " to " + std::to_string(t1) + " ms every " +
                std::to_string(spec.period_ms) + " ms; the log covers " +
                std::to_string(log.time_ms.front()) + " to " + std::to_string(log.time_ms.back()) +
                " ms without gaps there");
  for (int k = 0; k < spec.length; ++k) out[std::size_t(k)] = log.at(first + std::size_t(k), col);
}

/// The rate the real-time loop and cacc's shipped models run at: 100 samples are 100 ms.
inline constexpr double window_rate_hz = 1000;

/// Refuses a log sampled at another rate than `rate_hz` (a model's), naming both rates and the
/// remedy (windows of 100 samples of a 500 Hz log would be 200 ms, and every spectrum bin would
/// move). `whose` names the windows ("the model's"); empty: cacc's, those of its shipped models.
inline void check_rate(const io::TorqueLog& log, const std::string& where,
                       double rate_hz = window_rate_hz, const std::string& whose = {}) {
  if (std::abs(log.sample_rate_hz - rate_hz) <= 1e-6 * rate_hz) return;
  const int period = window_period_ms(rate_hz);
  throw Error(where + ": sampled at " + rate_str(log.sample_rate_hz) + ", but " +
              (whose.empty() ? "cacc's windows and models are " : whose + " windows are ") +
              std::to_string(period ? window_ms / period : 0) + " samples at " + rate_str(rate_hz) +
              " (100 ms); resample it: cacc-convert --input " + where + " --resample-hz " +
              number_str(rate_hz) + " --out LOG.h5");
}

/// The log with its joint columns in the order of `ids` (torques, joint state, per-joint labels,
/// names and ids): a model's columns matched by joint id, never by position (the same log with
/// its columns stored in reverse order dropped a whole-arm model from recall 1.0 to 0.0). Empty
/// `ids`: the log as it is. Throws one line naming `where` (the log) and `whose` (the model) for
/// a joint the log lacks.
inline io::TorqueLog select_joints(io::TorqueLog log, const std::vector<int>& ids,
                                   const std::string& where, const std::string& whose) {
  if (ids.empty() || ids == log.joint_ids) return log;
  const auto list = [](const std::vector<int>& v) {
    std::string s;
    for (int id : v) s += (s.empty() ? "" : " ") + std::to_string(id);
    return s;
  };
  std::vector<std::size_t> cols;
  for (int id : ids) {
    const auto it = std::find(log.joint_ids.begin(), log.joint_ids.end(), id);
    if (it == log.joint_ids.end())
      throw Error(where + ": has no joint " + std::to_string(id) + " (its joints: " +
                  list(log.joint_ids) + "; " + whose + " reads joints " + list(ids) + ")");
    cols.push_back(std::size_t(it - log.joint_ids.begin()));
  }
  const std::size_t n = log.samples(), J = log.joints(), K = cols.size();
  const auto pick = [&](auto& v) {
    if (v.size() != n * J) return;
    std::remove_reference_t<decltype(v)> out(n * K);
    for (std::size_t i = 0; i < n; ++i)
      for (std::size_t k = 0; k < K; ++k) out[i * K + k] = v[i * J + cols[k]];
    v = std::move(out);
  };
  pick(log.tau), pick(log.q), pick(log.qd), pick(log.joint_label);
  std::vector<std::string> names;
  for (std::size_t c : cols)
    names.push_back(c < log.joint_names.size() ? log.joint_names[c] : std::string());
  log.joint_names = std::move(names);
  log.joint_ids = ids;
  return log;
}

/// Refuses a log whose samples are not `period_ms` apart throughout (a gap in time_ms): the
/// real-time loop takes one sample a tick, so a 10 s gap would pass as 10 ms and every window
/// across it mix two moments. Throws one line naming `where` and the first gap.
inline void check_no_gaps(const io::TorqueLog& log, int period_ms, const std::string& where) {
  for (std::size_t i = 1; i < log.time_ms.size(); ++i)
    if (log.time_ms[i] - log.time_ms[i - 1] != period_ms)
      throw Error(where + ": time_ms steps from " + std::to_string(log.time_ms[i - 1]) + " to " +
                  std::to_string(log.time_ms[i]) + " ms at sample " + std::to_string(i) +
                  "; the real-time loop takes one sample every " + std::to_string(period_ms) +
                  " ms (repair the timing: cacc-convert --resample-hz " +
                  number_str(1000.0 / period_ms) + ")");
}

/// The range of decision points [first, last] whose windows the log holds.
inline std::pair<std::int64_t, std::int64_t> window_range(const io::TorqueLog& log,
                                                          const WindowSpec& spec) {
  return dsp::window_range(log.time_ms, spec);
}

} // namespace cacc::data
