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

/// The class sets a log, a dataset and a model may have. Class ids are the same in both (0 No
/// Contact, 1 Contact, 2 Collision, 3 Collision during a contact, as /label stores them): a
/// two-class log (No Contact, Collision: a robot whose labels say only "collision") has labels
/// 0 and 2. Its dataset and model number their classes 0 and 1 (class_index).
enum class ClassSet : std::uint8_t { three, two };

/// The class names of a set, in the order a dataset's and a model's outputs are.
inline const std::vector<std::string>& class_names(ClassSet s) {
  static const std::vector<std::string> three{"No Contact", "Contact", "Collision"},
      two{"No Contact", "Collision"};
  return s == ClassSet::two ? two : three;
}

/// "two" or "three".
inline const char* class_set_name(ClassSet s) { return s == ClassSet::two ? "two" : "three"; }

/// The set whose names are `names` (a model's or a dataset's classes): two for No Contact and
/// Collision, else three (the thesis's, and sets of more names, as before).
inline ClassSet class_set_of(const std::vector<std::string>& names) {
  return names == class_names(ClassSet::two) ? ClassSet::two : ClassSet::three;
}

/// The index of class id `id` (0-3) among a dataset's classes of set `s`: itself for three (3,
/// Collision during a contact, stays 3), 0 and 1 for two (No Contact; Collision, with or without
/// contact). A two-class log holds no Contact (1): read_log refuses one.
constexpr std::uint8_t class_index(std::uint8_t id, ClassSet s) noexcept {
  return s == ClassSet::two ? std::uint8_t((id & 2) ? 1 : 0) : id;
}

/// The class id of a network's output index `k` under set `s` (the inverse of class_index).
constexpr int class_id(int k, ClassSet s) noexcept { return s == ClassSet::two && k == 1 ? 2 : k; }

struct TorqueLog {
  double sample_rate_hz = 1000;
  /// The classes its labels tell apart (the attribute /label@classes): a two-class log labels
  /// Collision (2) and No Contact (0) only.
  ClassSet classes = ClassSet::three;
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
