#pragma once
/// \file
/// A torque log in memory (docs/log-format.md; read and written by io/log_file.hpp, made by the
/// simulator and cacc-convert): external torques per sample and joint, time stamps, labels and
/// the joints' ids, with optional joint state and events. Plain data, no file format: code that
/// only reads logs (the baselines) needs nothing else.
#include "cacc/core/error.hpp"

#include <algorithm>
#include <cstdint>
#include <string>
#include <vector>

namespace cacc {

/// One labelled episode of a log (a contact, a collision), as the simulator knows it.
struct LogEvent {
  std::int64_t start_ms = 0, end_ms = 0; ///< [start, end)
  std::uint8_t cls = 0;                  ///< class id, as /label
  std::int32_t link = -1;                ///< link the force acts on (0-based), -1 unknown
  double peak_force_n = 0;
  std::string description;
};

struct TorqueLog {
  double sample_rate_hz = 1000;
  std::vector<std::string> joint_names;
  std::vector<int> joint_ids;        ///< a robot's own numbering (Justin's left arm: 11-17)
  std::vector<double> tau;           ///< [samples][joints], row-major, Nm
  std::vector<std::int64_t> time_ms; ///< [samples]
  std::vector<std::uint8_t> label;   ///< [samples], or empty when the log has no labels
  /// The class each joint feels, [samples][joints] like tau, or empty: optional /joint_label
  /// (the simulator writes it: an event's class on the joints its force loads, 0 elsewhere).
  std::vector<std::uint8_t> joint_label;
  std::vector<LogEvent> events;
  /// Joint positions (rad) and velocities (rad/s), [samples][joints] like tau, or empty: optional
  /// /q and /qd (what a time-varying observer threshold needs).
  std::vector<double> q, qd;

  std::size_t joints() const noexcept { return joint_ids.size(); }
  std::size_t samples() const noexcept { return time_ms.size(); }
  double at(std::size_t i, std::size_t j) const noexcept { return tau[i * joints() + j]; }

  /// Column of the joint with this id; throws naming the ids the log has.
  std::size_t column(int joint_id) const {
    for (std::size_t j = 0; j < joint_ids.size(); ++j)
      if (joint_ids[j] == joint_id) return j;
    std::string ids;
    for (int id : joint_ids) ids += (ids.empty() ? "" : ", ") + std::to_string(id);
    throw Error("no joint " + std::to_string(joint_id) + " in the log (joints: " + ids + ")");
  }
  /// Index of the first sample with time_ms >= t (samples() if none).
  std::size_t index_at(std::int64_t t) const noexcept {
    return std::size_t(std::lower_bound(time_ms.begin(), time_ms.end(), t) - time_ms.begin());
  }
  /// Keeps samples [begin, end) only (clamped to the log), every per-sample array cut alike, in
  /// place; events stay as they are (their times are the log's).
  void keep(std::size_t begin, std::size_t end) {
    end = std::min(end, samples()), begin = std::min(begin, end);
    const std::size_t per = joints();
    auto cut = [&](auto& v, std::size_t n) {
      if (v.empty()) return;
      v.erase(v.begin() + std::ptrdiff_t(end * n), v.end());
      v.erase(v.begin(), v.begin() + std::ptrdiff_t(begin * n));
    };
    cut(tau, per), cut(q, per), cut(qd, per), cut(joint_label, per), cut(time_ms, 1), cut(label, 1);
  }
};

} // namespace cacc
