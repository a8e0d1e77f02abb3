#pragma once
/// \file
/// Hard-example mining (`cacc-mine`, then `cacc-dataset --hard-examples`): the windows of labelled
/// training logs that a trained model gets wrong in the real-time loop, to be added to its
/// training set again and fine-tuned on (`cacc-train --init`). A window is a false alarm when the
/// loop calls it Collision with at least a given probability while no collision is labelled within
/// a margin of its decision point (so the edges of a collision, whose labels are a matter of
/// milliseconds, are not counted), and a missed collision when its decision point is labelled
/// Collision and its Collision probability stays below another. The record is the loop's
/// (rt::LoopTrace, as cacc-calibrate keeps it); the list is a ';'-separated text file.
#include "cacc/core/error.hpp"
#include "cacc/core/parse.hpp"
#include "cacc/data/thesis_dataset.hpp"
#include "cacc/data/windows.hpp"
#include "cacc/eval/detection.hpp"
#include "cacc/io/atomic.hpp"
#include "cacc/realtime/calibrate.hpp"

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <fstream>
#include <limits>
#include <span>
#include <string>
#include <vector>

namespace cacc::data {

enum class HardKind : std::uint8_t { false_alarm = 0, missed = 1 };
inline const char* hard_kind_name(HardKind k) {
  return k == HardKind::false_alarm ? "false_alarm" : "missed";
}

/// One mined window: its log, decision point and joint (-1: the whole arm's window).
struct HardExample {
  std::string log;
  std::int64_t ms = 0; ///< decision point
  int joint = -1;
  std::uint8_t label = 0; ///< the log's label at the decision point
  float p_collision = 0;  ///< the model's Collision probability for the window
  HardKind kind = HardKind::false_alarm;
};

struct MiningRules {
  float false_alarm_probability = 0.9f; ///< a false alarm's Collision probability, at least
  float missed_probability = 0.5f;      ///< a missed collision's Collision probability, below
  int margin_ms = 200; ///< no collision labelled this close to a false alarm's decision point
};

inline void check_mining_rules(const MiningRules& r) {
  if (!(r.false_alarm_probability > 0 && r.false_alarm_probability <= 1))
    throw Error("--false-alarm-probability must be in (0, 1]");
  if (!(r.missed_probability >= 0 && r.missed_probability <= 1))
    throw Error("--missed-probability must be in [0, 1]");
  if (r.margin_ms < 0) throw Error("--margin-ms must be at least 0");
}

/// The hard windows of one log's loop record: tick i's window ends at sample i, so its decision
/// point is sample i - spec's tail (the log at the model's rate). `joint_ids`: the log's columns;
/// `whole_arm`: the model sees the arm in one window (every column of the record holds it, the
/// first is read, reported as joint -1). In order of tick, then joint.
inline std::vector<HardExample> mine_hard_examples(const rt::LoopTrace& t, const WindowSpec& spec,
                                                   std::span<const int> joint_ids, bool whole_arm,
                                                   const MiningRules& rules,
                                                   const std::string& log) {
  check_mining_rules(rules);
  const std::size_t n = t.time_ms.size();
  const std::size_t J = n ? t.cls.size() / n : joint_ids.size(); // the loop's joints
  if (t.label.size() != n || t.cls.size() != n * J || t.p_collision.size() != n * J)
    throw Error(log + ": the loop's record and the log differ in length");
  if (!whole_arm && joint_ids.size() != std::size_t(J))
    throw Error(log + ": " + std::to_string(joint_ids.size()) + " joints; the loop has " +
                std::to_string(J));
  // The distance of every sample to the nearest one labelled Collision (ms), both ways.
  constexpr std::int64_t far = std::numeric_limits<std::int64_t>::max() / 4;
  std::vector<std::int64_t> to_collision(n, far);
  std::int64_t last = -far;
  for (std::size_t i = 0; i < n; ++i) {
    if (eval::is_collision(t.label[i])) last = t.time_ms[i];
    to_collision[i] = t.time_ms[i] - last;
  }
  last = far;
  for (std::size_t i = n; i-- > 0;) {
    if (eval::is_collision(t.label[i])) last = t.time_ms[i];
    to_collision[i] = std::min(to_collision[i], last - t.time_ms[i]);
  }
  const std::size_t tail = std::size_t(spec.length - 1 - spec.lead);
  std::vector<HardExample> out;
  for (std::size_t i = tail; i < n; ++i) {
    const std::size_t d = i - tail; // the decision point's sample
    const std::uint8_t y = t.label[d];
    for (std::size_t j = 0; j < (whole_arm ? 1 : J); ++j) {
      const std::size_t at = i * J + j;
      if (t.cls[at] < 0) continue; // no window classified here
      const float p = t.p_collision[at];
      HardKind kind;
      if (eval::is_collision(y)) {
        if (!(p < rules.missed_probability)) continue;
        kind = HardKind::missed;
      } else {
        if (t.cls[at] < 2 || !(p >= rules.false_alarm_probability) ||
            to_collision[d] <= rules.margin_ms)
          continue;
        kind = HardKind::false_alarm;
      }
      out.push_back({log, t.time_ms[d], whole_arm ? -1 : joint_ids[std::size_t(j)], y, p, kind});
    }
  }
  return out;
}

inline constexpr const char* hard_examples_header = "log;decision_ms;joint;label;p_collision;kind";

/// Writes the list (header hard_examples_header, one window a line), staged and renamed.
inline void write_hard_examples(const std::string& path, std::span<const HardExample> list) {
  io::write_text_atomically(path, [&](std::ostream& os) {
    os << hard_examples_header << "\n";
    char p[32];
    for (const auto& h : list) {
      std::snprintf(p, sizeof p, "%.6g", double(h.p_collision));
      os << h.log << ';' << h.ms << ';' << h.joint << ';' << int(h.label) << ';' << p << ';'
         << hard_kind_name(h.kind) << '\n';
    }
  });
}

/// Reads a list write_hard_examples wrote; every line checked, errors name the file and line.
inline std::vector<HardExample> read_hard_examples(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw Error(path + ": cannot open");
  std::string line;
  if (!std::getline(in, line)) throw Error(path + ": empty file");
  if (!line.empty() && line.back() == '\r') line.pop_back();
  if (line != hard_examples_header)
    throw Error(path + " line 1: expected the header " + std::string(hard_examples_header) +
                " (cacc-mine writes it)");
  std::vector<HardExample> out;
  for (int n = 2; std::getline(in, line); ++n) {
    if (line.empty() || line == "\r") continue;
    const std::string where = path + " line " + std::to_string(n);
    const auto f = detail::split_line(line);
    if (f.size() != 6 || f[0].empty()) throw Error(where + ": expected " + hard_examples_header);
    HardExample h;
    h.log = f[0];
    h.ms = parse_integer(f[1], where + ": decision_ms");
    h.joint = detail::to_int(f[2], where);
    const int label = detail::to_int(f[3], where);
    if (label < 0 || label > 3) throw Error(where + ": label " + f[3] + " is not 0..3");
    h.label = std::uint8_t(label);
    const double p = parse_real(f[4], where + ": p_collision");
    if (!(p >= 0 && p <= 1)) throw Error(where + ": p_collision " + f[4] + " is not 0..1");
    h.p_collision = float(p);
    if (f[5] == "false_alarm")
      h.kind = HardKind::false_alarm;
    else if (f[5] == "missed")
      h.kind = HardKind::missed;
    else
      throw Error(where + ": kind '" + f[5] + "' is not false_alarm or missed");
    out.push_back(std::move(h));
  }
  return out;
}

} // namespace cacc::data
