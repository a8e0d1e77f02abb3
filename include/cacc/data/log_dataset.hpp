#pragma once
/// \file
/// Windows of torque logs as a dataset: every decision point (stride 1 ms by default) of every
/// chosen joint, labelled by the log's label at the decision point, split into Train / Test /
/// Predict by whole logs or by time blocks, never by window (neighbouring windows share 99 % of
/// their samples). Windows that would reach across a block boundary into another split are dropped,
/// so no sample is on both sides. Optional class balancing by undersampling Train, and hard
/// examples (data/hard_examples.hpp) added to Train again.
#include "cacc/core/error.hpp"
#include "cacc/core/fingerprint.hpp"
#include "cacc/core/random.hpp"
#include "cacc/data/windows.hpp"
#include "cacc/eval/detection.hpp"
#include "cacc/io/log_file.hpp"

#include <algorithm>
#include <cstdint>
#include <limits>
#include <map>
#include <numeric>
#include <optional>
#include <string>
#include <vector>

namespace cacc::data {

/// A fingerprint of what a log recorded (FNV-1a over its time stamps and torques): two files
/// with the same fingerprint hold the same recording, whatever their names.
inline std::uint64_t recording_fingerprint(const io::TorqueLog& log) {
  Fnv1a h;
  h.add_bytes(log.time_ms.data(), log.time_ms.size() * sizeof(std::int64_t));
  h.add_bytes(log.tau.data(), log.tau.size() * sizeof(double));
  return h.h;
}

/// Refuses a recording given twice (fingerprints[l]: log l's recording_fingerprint, paths[l]
/// its file): its windows would land in Train and in Test, and the test score would be one of
/// training data. The error names both files.
inline void check_distinct_recordings(const std::vector<std::uint64_t>& fingerprints,
                                      const std::vector<std::string>& paths,
                                      const std::string& flag) {
  std::map<std::uint64_t, std::size_t> seen;
  for (std::size_t l = 0; l < fingerprints.size(); ++l)
    if (const auto [it, fresh] = seen.emplace(fingerprints[l], l); !fresh)
      throw Error(flag + ": " + paths[l] + " holds the same recording as " + paths[it->second] +
                  " (the same samples): a log given twice would put its windows in Train and "
                  "in Test");
}

enum class Split : std::uint8_t { train = 0, test = 1, predict = 2 };
inline const char* split_name(Split s) {
  return s == Split::train ? "Train" : s == Split::test ? "Test" : "Predict";
}

struct WindowRef {
  std::size_t log = 0; ///< index into the logs
  // label: the class index in the logs' class set (class_index: a two-class log's Collision is 1)
  std::size_t col = 0; ///< column in that log
  int joint = 0;       ///< joint id (-1: the whole arm, LogDatasetOptions::whole_arm)
  std::int64_t ms = 0; ///< decision point
  std::uint8_t label = 0;
  Split split = Split::train;
  std::int64_t group = 0; ///< (log, block): the unit of grouped cross-validation
};

struct LogDatasetOptions {
  WindowSpec spec;
  int stride_ms = 1;
  std::vector<int> joints; ///< joint ids; empty: all
  bool split_by_log = false;
  std::int64_t block_ms = 2000;
  double test_fraction = 0.2, predict_fraction = 0.0;
  bool balance = false;          ///< undersample Train to the rarest class
  std::size_t max_per_class = 0; ///< cap per class and split (0: none), taken at random
  std::uint64_t seed = 1;
  /// Label a collision only on the joints that can feel it: a force on link k of a serial chain
  /// (the log's columns in chain order, base first) makes torque on joints 0..k alone, so the
  /// windows of joints past the link of the log's collision event get the label without the
  /// collision (2 -> 0, 3 -> 1). Needs /events with links (the simulator writes them).
  bool label_by_link = false;
  /// Label each joint's windows by the class that joint feels (/joint_label, which the simulator
  /// writes), and leave out the windows of a joint that feels none of the events acting at the
  /// decision point (a quiet joint's window during another joint's event shows nothing of it).
  bool label_by_joint = false;
  /// One window per decision point for all the chosen joints together (col: the first of them,
  /// joint -1), labelled by the log's label: for representations of the whole arm.
  bool whole_arm = false;
  /// Windows added to Train again after the sampling, `extra_repeat` times each, labelled like
  /// every window (hard examples, cacc-dataset --hard-examples): a log, a decision point and a
  /// joint id (-1: every chosen joint's window there; a whole-arm dataset's window ignores it).
  /// One that falls in Test or Predict: see enumerate_windows.
  struct Extra {
    std::size_t log = 0;
    std::int64_t ms = 0;
    int joint = -1;
  };
  std::vector<Extra> extra;
  int extra_repeat = 1;
};

/// The label of column `col` at sample i under LogDatasetOptions::label_by_link.
inline std::uint8_t label_seen_by(const io::TorqueLog& log, std::size_t i, std::size_t col) {
  const std::uint8_t y = log.label[i];
  if (!eval::is_collision(y)) return y;
  const std::int64_t ms = log.time_ms[i];
  for (const auto& e : log.events)
    if (eval::is_collision(e.cls) && e.link >= 0 && e.start_ms <= ms && ms < e.end_ms)
      if (col <= std::size_t(e.link)) return y;
  return std::uint8_t(y & 1); // no collision this joint can feel acts here
}

/// The windows of the logs under `o`. A hard example (o.extra) that falls in Test or Predict is
/// an error, or, given `extra_left_out`, counted there and left out.
inline std::vector<WindowRef> enumerate_windows(const std::vector<io::TorqueLog>& logs,
                                                const LogDatasetOptions& o,
                                                std::size_t* extra_left_out = nullptr) {
  if (o.stride_ms < 1) throw Error("stride must be at least 1 ms");
  if (o.extra_repeat < 1) throw Error("hard examples must be repeated at least once");
  if (o.test_fraction < 0 || o.predict_fraction < 0 || o.test_fraction + o.predict_fraction >= 1)
    throw Error("test and predict fractions must be >= 0 and leave something to train on");
  if (!o.split_by_log && o.block_ms < 4 * o.spec.span_ms())
    throw Error("time blocks must be at least 4 windows long");
  if (o.whole_arm && (o.label_by_link || o.label_by_joint))
    throw Error(std::string(o.label_by_link ? "--label-by-link" : "--label-by-joint") +
                " labels single joints; a whole-arm window holds all of them");
  if (o.label_by_link && o.label_by_joint)
    throw Error("--label-by-link and --label-by-joint are two ways to label joints: choose one");
  Rng rng(o.seed);

  // Units that are split as a whole: logs, or (log, block). Stratified by the rarest class they
  // hold, so every split gets collisions when there are enough of them.
  struct Unit {
    std::size_t log;
    std::int64_t block;
    int rarest = 0;
    Split split = Split::train;
  };
  std::vector<Unit> units;
  std::map<std::pair<std::size_t, std::int64_t>, std::size_t> unit_of;
  auto block_of = [&](std::int64_t ms) { return o.split_by_log ? 0 : ms / o.block_ms; };
  for (std::size_t l = 0; l < logs.size(); ++l) {
    const auto& log = logs[l];
    if (log.label.empty())
      throw Error("log " + std::to_string(l + 1) + " has no /label: a dataset needs labels");
    if (log.classes != logs.front().classes)
      throw Error("log " + std::to_string(l + 1) + " has " + class_set_name(log.classes) +
                  " classes, log 1 " + class_set_name(logs.front().classes) +
                  ": a dataset's logs share one class set (cacc-convert --classes)");
    check_rate(log, "log " + std::to_string(l + 1), o.spec.rate_hz(), "the dataset's");
    if (o.label_by_joint && log.joint_label.empty())
      throw Error("log " + std::to_string(l + 1) +
                  " has no /joint_label: cannot label by joint (cacc-simulate writes it)");
    if (o.label_by_link &&
        std::none_of(
            log.events.begin(), log.events.end(),
            [](const io::LogEvent& e) { return eval::is_collision(e.cls) && e.link >= 0; }) &&
        std::any_of(log.label.begin(), log.label.end(),
                    [](std::uint8_t y) { return eval::is_collision(y); }))
      throw Error("log " + std::to_string(l + 1) +
                  " has collisions but no /events with their links: cannot label by link");
    for (std::size_t i = 0; i < log.samples(); ++i) {
      const auto key = std::pair(l, block_of(log.time_ms[i]));
      auto it = unit_of.find(key);
      if (it == unit_of.end())
        it = unit_of.emplace(key, units.size()).first, units.push_back({l, key.second});
      units[it->second].rarest = std::max(units[it->second].rarest, int(log.label[i]));
    }
  }
  for (int stratum = 0; stratum <= 3; ++stratum) {
    std::vector<std::size_t> idx;
    for (std::size_t u = 0; u < units.size(); ++u)
      if (units[u].rarest == stratum) idx.push_back(u);
    for (std::size_t k = idx.size(); k > 1; --k)
      std::swap(idx[k - 1], idx[std::size_t(rng.uniform() * double(k))]);
    const std::size_t n_test = std::size_t(std::llround(o.test_fraction * double(idx.size())));
    const std::size_t n_pred = std::size_t(std::llround(o.predict_fraction * double(idx.size())));
    for (std::size_t k = 0; k < idx.size(); ++k)
      units[idx[k]].split = k < n_test            ? Split::test
                            : k < n_test + n_pred ? Split::predict
                                                  : Split::train;
  }

  auto columns_of = [&](const io::TorqueLog& log) {
    std::vector<std::size_t> cols;
    if (o.joints.empty())
      for (std::size_t c = 0; c < log.joints(); ++c) cols.push_back(c);
    else
      for (int j : o.joints) cols.push_back(log.column(j));
    return cols;
  };
  // The windows of log l at decision point ms (ms a sample of it inside its window range),
  // handed to f: none where they would reach into a block of another split.
  auto windows_at = [&](std::size_t l, const std::vector<std::size_t>& cols, std::int64_t ms,
                        auto&& f) {
    const auto& log = logs[l];
    const std::size_t i = log.index_at(ms);
    if (i >= log.samples() || log.time_ms[i] != ms) return;
    const std::size_t u = unit_of.at({l, block_of(ms)});
    // Drop windows whose samples reach into a block of another split.
    const std::int64_t lo = ms - o.spec.lead_ms(), hi = ms + o.spec.tail_ms();
    const auto lo_unit = unit_of.find({l, block_of(lo)}), hi_unit = unit_of.find({l, block_of(hi)});
    if ((lo_unit != unit_of.end() && units[lo_unit->second].split != units[u].split) ||
        (hi_unit != unit_of.end() && units[hi_unit->second].split != units[u].split))
      return;
    if (o.whole_arm)
      f(WindowRef{l, cols.front(), -1, ms, class_index(log.label[i], log.classes), units[u].split,
                  std::int64_t(u)});
    else
      for (std::size_t c : cols) {
        std::uint8_t y = o.label_by_link ? label_seen_by(log, i, c) : log.label[i];
        if (o.label_by_joint) {
          y = log.joint_label[i * log.joints() + c];
          if (y == 0 && log.label[i] != 0) continue; // it feels nothing of what acts here
        }
        f(WindowRef{l, c, log.joint_ids[c], ms, class_index(y, log.classes), units[u].split,
                    std::int64_t(u)});
      }
  };
  // Every window in order, handed to f (twice: counted, then kept). A list of every window, 48
  // bytes each, grew by about 15 MB a five-minute log at stride 1 (measured over 40 logs; some
  // 6 GB for 384) where --max-per-class kept a few hundred thousand.
  auto for_each_window = [&](auto&& f) {
    for (std::size_t l = 0; l < logs.size(); ++l) {
      const auto cols = columns_of(logs[l]);
      const auto [first, last] = window_range(logs[l], o.spec);
      for (std::int64_t ms = first; ms <= last; ms += o.stride_ms) windows_at(l, cols, ms, f);
    }
  };

  // Which windows of each (split, class) survive the sampling: their positions among that
  // (split, class)'s windows in order, or all of them.
  std::size_t counts[3][4] = {};
  for_each_window([&](const WindowRef& w) { ++counts[std::size_t(w.split)][w.label]; });
  std::optional<std::vector<std::uint32_t>> kept[3][4];
  auto keep_at_most = [&](Split s, std::size_t cls, std::size_t cap) {
    auto& k = kept[std::size_t(s)][cls];
    const std::size_t n = counts[std::size_t(s)][cls];
    if ((k ? k->size() : n) <= cap) return;
    if (n > std::numeric_limits<std::uint32_t>::max())
      throw Error("more than 2^32 windows of one class: sample them with a larger --stride");
    std::vector<std::uint32_t> idx;
    if (k)
      idx = std::move(*k);
    else
      idx.resize(n), std::iota(idx.begin(), idx.end(), 0u);
    for (std::size_t m = idx.size(); m > 1; --m)
      std::swap(idx[m - 1], idx[std::size_t(rng.uniform() * double(m))]);
    idx.resize(cap);
    std::sort(idx.begin(), idx.end());
    k = std::move(idx);
  };
  if (o.balance) {
    std::size_t rarest = SIZE_MAX;
    for (std::size_t c = 0; c < 4; ++c)
      if (counts[0][c] > 0) rarest = std::min(rarest, counts[0][c]);
    for (std::size_t c = 0; c < 4; ++c) keep_at_most(Split::train, c, rarest);
  }
  if (o.max_per_class > 0)
    for (Split s : {Split::train, Split::test, Split::predict})
      for (std::size_t c = 0; c < 4; ++c) keep_at_most(s, c, o.max_per_class);

  std::vector<WindowRef> out;
  std::size_t seen[3][4] = {}, next[3][4] = {};
  for_each_window([&](const WindowRef& w) {
    const std::size_t s = std::size_t(w.split), pos = seen[s][w.label]++;
    const auto& k = kept[s][w.label];
    if (k) {
      auto& n = next[s][w.label];
      if (n >= k->size() || (*k)[n] != pos) return;
      ++n;
    }
    out.push_back(w);
  });
  for (const auto& e : o.extra) {
    const std::string where =
        "hard example at " + std::to_string(e.ms) + " ms of log " + std::to_string(e.log + 1);
    if (e.log >= logs.size()) throw Error(where + ": no such log");
    const auto& log = logs[e.log];
    auto cols = columns_of(log);
    if (!o.whole_arm && e.joint >= 0) {
      std::size_t c = 0;
      try {
        c = log.column(e.joint);
      } catch (const Error& x) {
        throw Error(where + ": " + x.what());
      }
      if (std::find(cols.begin(), cols.end(), c) == cols.end())
        throw Error(where + ": joint " + std::to_string(e.joint) + " is not among --joints");
      cols = {c};
    }
    const auto [first, last] = window_range(log, o.spec);
    const std::size_t i = log.index_at(e.ms);
    if (e.ms < first || e.ms > last || i >= log.samples() || log.time_ms[i] != e.ms)
      throw Error(where + ": no window of the log has this decision point");
    std::size_t found = 0;
    windows_at(e.log, cols, e.ms, [&](const WindowRef& w) {
      ++found;
      if (w.split != Split::train) {
        if (!extra_left_out)
          throw Error(where + ": a window of " + split_name(w.split) +
                      ", not of Train (mine only what the model trains on)");
        ++*extra_left_out;
        return;
      }
      for (int r = 0; r < o.extra_repeat; ++r) out.push_back(w);
    });
    if (found == 0) { // it reaches into a block of another split (or its joint feels nothing)
      if (!extra_left_out && !o.label_by_joint)
        throw Error(where + ": its window reaches into a block of Test or Predict");
      if (extra_left_out) ++*extra_left_out;
    }
  }
  return out;
}

} // namespace cacc::data
