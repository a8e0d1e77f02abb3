#pragma once
/// \file
/// Choosing the loop's operating point on labelled logs (`cacc-calibrate`): the loop runs each
/// log once with plain argmax and records, per tick and joint, the class of each window and its
/// Collision probability; every candidate operating point is then replayed from that record
/// through the same rt::Debouncer and scored with eval::detect, the rules cacc-replay reports.
/// Only the Collision state is replayed (the confirmation of Contact cannot change it).
#include "cacc/eval/detection.hpp"
#include "cacc/realtime/debounce.hpp"
#include "cacc/realtime/operating_point.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <optional>
#include <span>
#include <stdexcept>
#include <vector>

namespace cacc::rt {

/// What the loop recorded over one labelled log, tick by tick.
struct LoopTrace {
  std::span<const std::int64_t> time_ms;
  std::span<const std::uint8_t> label;
  std::span<const std::int8_t> cls;   ///< [tick * J + joint]: argmax class (2 and up: 2), -1: none
  std::span<const float> p_collision; ///< [tick * J + joint]: its Collision probability
  int period_ms = 1;                  ///< ms a tick (1: 1 kHz; the model's rate)
};

/// The detection rules of a loop ticking every `period_ms` with a hold of `hold_ticks`: a
/// Collision state up to 200 ms after a collision still detects it (cacc-replay's rule).
inline eval::DetectionRules detection_rules(int period_ms, int hold_ticks) {
  return {std::size_t(ticks_of_ms(200, period_ms)), std::size_t(hold_ticks)};
}

/// The arm's Collision state per tick (2 or 0) the loop would have had at `p`: a window is a
/// Collision when its argmax is and its Collision probability reaches p.collision_probability
/// (StreamingClassifier's rule), debounced with p's confirmations and hold.
/// The joints of the trace (its arrays' columns: `joints` of the loop) come from their length.
inline std::vector<std::uint8_t> collision_states(const LoopTrace& t, const OperatingPoint& p) {
  const std::size_t n = t.time_ms.size();
  const std::size_t J = n ? t.cls.size() / n : 0;
  if (t.cls.size() != n * J || t.p_collision.size() != n * J || J > std::size_t(max_joints))
    throw std::invalid_argument("cacc::rt::collision_states: the trace's arrays differ in length");
  Debouncer<max_joints> d(debounce_config(p, t.period_ms));
  std::vector<std::uint8_t> state(n, 0);
  for (std::size_t i = 0; i < n; ++i) {
    for (int j = 0; j < int(J); ++j) {
      const std::size_t at = i * J + std::size_t(j);
      if (t.cls[at] < 0) continue;
      const bool collision = t.cls[at] >= 2 && (p.collision_probability <= 0 ||
                                                t.p_collision[at] >= p.collision_probability);
      d.classified(j, collision ? 2 : 0, std::int64_t(i));
    }
    state[i] = d.update(std::int64_t(i)) == 2 ? 2 : 0;
  }
  return state;
}

struct SweepRow {
  OperatingPoint point;
  eval::Detection detection; ///< pooled over the logs
};

/// Every pair of `thresholds` (0: argmax) and Collision `confirmations`, the rest of `base`
/// kept, scored over all traces pooled.
inline std::vector<SweepRow> sweep(std::span<const LoopTrace> traces,
                                   std::span<const float> thresholds,
                                   std::span<const int> confirmations, const OperatingPoint& base) {
  std::vector<SweepRow> rows;
  for (const float thr : thresholds)
    for (const int confirm : confirmations) {
      SweepRow r;
      r.point = base;
      r.point.collision_probability = thr, r.point.confirm_collision = confirm;
      check_operating_point(r.point, "sweep");
      for (const auto& t : traces)
        r.detection +=
            eval::detect(t.time_ms, t.label, collision_states(t, r.point),
                         detection_rules(t.period_ms, ticks_of_ms(r.point.hold_ms, t.period_ms)));
      rows.push_back(std::move(r));
    }
  return rows;
}

/// The row of the highest recall among those with at most `max_alarms_per_min` false alarms a
/// minute and a median delay of at most `max_delay_ms` (a row that finds nothing has no delay and
/// does not qualify). Ties go to fewer false alarms, then the shorter median delay, then the
/// higher threshold, then fewer confirmations. Nothing when no row qualifies.
inline std::optional<std::size_t> choose(const std::vector<SweepRow>& rows,
                                         double max_alarms_per_min, double max_delay_ms) {
  std::optional<std::size_t> best;
  auto better = [&](const SweepRow& a, const SweepRow& b) {
    const auto& x = a.detection;
    const auto& y = b.detection;
    if (x.recall() != y.recall()) return x.recall() > y.recall();
    if (x.false_alarms_per_min() != y.false_alarms_per_min())
      return x.false_alarms_per_min() < y.false_alarms_per_min();
    if (x.delay_median() != y.delay_median()) return x.delay_median() < y.delay_median();
    if (a.point.collision_probability != b.point.collision_probability)
      return a.point.collision_probability > b.point.collision_probability;
    return a.point.confirm_collision < b.point.confirm_collision;
  };
  for (std::size_t i = 0; i < rows.size(); ++i) {
    const auto& d = rows[i].detection;
    if (d.found() == 0 || !(d.false_alarms_per_min() <= max_alarms_per_min) ||
        !(d.delay_median() <= max_delay_ms))
      continue;
    if (!best || better(rows[i], rows[*best])) best = i;
  }
  return best;
}

/// Recall given up, at most, for a shorter delay when no delay limit is given.
inline constexpr double recall_slack = 0.02;

/// The row chosen when no delay limit is given: the delay follows the data. Among the rows within
/// `max_alarms_per_min`, those whose recall is at most `slack` (0.02) below the best one's, the
/// shortest median delay wins (then fewer false alarms, the higher recall, the higher threshold,
/// fewer confirmations). A fixed limit (cacc-calibrate's old default of 20 ms) suits the
/// simulator's sharp 1 kHz onsets, not a real arm whose observer residual ramps over 50-100 ms:
/// this rule takes what the logs allow and gives up at most two points of recall for it. None
/// when no row finds a collision within the limit.
inline std::optional<std::size_t> choose_fastest(const std::vector<SweepRow>& rows,
                                                 double max_alarms_per_min,
                                                 double slack = recall_slack) {
  double best_recall = -1;
  for (const auto& r : rows)
    if (r.detection.found() > 0 && r.detection.false_alarms_per_min() <= max_alarms_per_min)
      best_recall = std::max(best_recall, r.detection.recall());
  if (best_recall < 0) return std::nullopt;
  std::optional<std::size_t> best;
  for (std::size_t i = 0; i < rows.size(); ++i) {
    const auto& d = rows[i].detection;
    if (d.found() == 0 || !(d.false_alarms_per_min() <= max_alarms_per_min) ||
        d.recall() < best_recall - slack - 1e-12)
      continue;
    if (!best) {
      best = i;
      continue;
    }
    const auto& b = rows[*best].detection;
    const auto& p = rows[i].point;
    const auto& q = rows[*best].point;
    if (d.delay_median() != b.delay_median() ? d.delay_median() < b.delay_median()
        : d.false_alarms_per_min() != b.false_alarms_per_min()
            ? d.false_alarms_per_min() < b.false_alarms_per_min()
        : d.recall() != b.recall() ? d.recall() > b.recall()
        : p.collision_probability != q.collision_probability
            ? p.collision_probability > q.collision_probability
            : p.confirm_collision < q.confirm_collision)
      best = i;
  }
  return best;
}

} // namespace cacc::rt
