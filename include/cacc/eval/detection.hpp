#pragma once
// Collision detection as a robot sees it: episodes from the labels of a log, and for a per-tick
// state trace (the debounced arm state of the real-time loop) the delay from each onset to the
// first Collision state, recall, and false alarms a minute; for a classifier called on windows at
// decision points (cacc-predict's windows of one joint, cacc-baseline's methods) the first window
// that calls each collision. One definition for cacc-replay, cacc-baseline, cacc-predict and
// whatever calibrates an operating point.
#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <optional>
#include <span>
#include <stdexcept>
#include <vector>

namespace cacc::eval {

/// Label bits of a log's /label (docs/log-format.md): 0 No Contact, 1 Contact, 2 Collision,
/// 3 Contact+Collision.
constexpr bool is_contact(int label) noexcept { return (label & 1) != 0; }
constexpr bool is_collision(int label) noexcept { return (label & 2) != 0; }

/// The value of a per-tick arm-state trace (0 No Contact, 1 Contact, 2 Collision) on a tick
/// whose state is no measurement: a sensor fault was inside the window (rt::StreamingClassifier
/// reports it so, never as No Contact). It is neither a detection nor a false alarm here (a
/// collision during a fault is missed: the detector could not see it), and a consumer that takes
/// every state from 2 up as Collision stops the arm on it.
inline constexpr std::uint8_t fault_state = 255;

/// A run of collision samples: indices [begin, end).
struct Episode {
  std::size_t begin = 0, end = 0;
};

/// How long an episode lasted: its samples times the sample period (time_ms: the log's stamps).
inline std::int64_t duration_ms(const Episode& ep, std::span<const std::int64_t> time_ms,
                                std::int64_t period_ms) {
  return time_ms[ep.end - 1] - time_ms[ep.begin] + period_ms;
}

/// Every maximal run of samples labelled Collision (or Contact+Collision), in order.
inline std::vector<Episode> collision_episodes(std::span<const std::uint8_t> label) {
  std::vector<Episode> out;
  for (std::size_t i = 0; i < label.size(); ++i) {
    if (!is_collision(label[i]) || (i > 0 && is_collision(label[i - 1]))) continue;
    std::size_t e = i;
    while (e < label.size() && is_collision(label[e])) ++e;
    out.push_back({i, e});
  }
  return out;
}

/// The labels with the samples between two collisions at most `gap_ms` apart (from the last
/// sample of one to the first of the next) labelled Collision too (a Contact kept as
/// Contact+Collision), so that one collision whose label flickers (real logs: 1-2-sample
/// fragments) counts once. time_ms: the samples' stamps; gap_ms 0: the labels as they are.
inline std::vector<std::uint8_t> merge_collision_gaps(std::span<const std::uint8_t> label,
                                                      std::span<const std::int64_t> time_ms,
                                                      std::int64_t gap_ms) {
  std::vector<std::uint8_t> out(label.begin(), label.end());
  if (gap_ms <= 0 || time_ms.size() != label.size()) return out;
  const auto eps = collision_episodes(label);
  for (std::size_t k = 1; k < eps.size(); ++k)
    if (time_ms[eps[k].begin] - time_ms[eps[k - 1].end - 1] <= gap_ms)
      for (std::size_t i = eps[k - 1].end; i < eps[k].begin; ++i) out[i] |= 2;
  return out;
}

/// The q-quantile of v (nearest rank below, as cacc-replay has always printed it); NaN if empty.
inline double quantile(std::vector<float> v, double q) {
  if (v.empty()) return std::numeric_limits<double>::quiet_NaN();
  std::sort(v.begin(), v.end());
  return double(v[std::min(v.size() - 1, std::size_t(q * double(v.size())))]);
}

struct Detection {
  std::vector<float> delays; ///< ms from each found collision's onset to its first Collision state
  std::size_t collisions = 0, alarms = 0;
  double minutes = 0;

  std::size_t found() const noexcept { return delays.size(); }
  /// Found collisions over labelled ones (1 when there is none to find).
  double recall() const noexcept { return collisions ? double(found()) / double(collisions) : 1.0; }
  double false_alarms_per_min() const noexcept {
    return minutes > 0 ? double(alarms) / minutes : 0.0;
  }
  double delay_median() const { return quantile(delays, 0.5); }
  double delay_p95() const { return quantile(delays, 0.95); }
  /// Pools another trace's detection into this one (several logs as one).
  Detection& operator+=(const Detection& o) {
    delays.insert(delays.end(), o.delays.begin(), o.delays.end());
    collisions += o.collisions, alarms += o.alarms, minutes += o.minutes;
    return *this;
  }
};

struct DetectionRules {
  /// A Collision state within this many ticks after a collision ends still detects it (and is
  /// no alarm): the windows that hold the collision come in up to a window later.
  std::size_t explain_ticks = 200;
  /// Ticks a confirmed state is held: a state still held from a collision is no alarm either.
  std::size_t hold_ticks = 0;
};

/// What happened to each labelled collision of one trace, and where the false alarms were.
struct DetectionEvents {
  std::vector<Episode> collisions;
  /// Per collision: the tick of its first Collision state, or -1 when it was missed.
  std::vector<std::ptrdiff_t> detected_at;
  std::vector<std::size_t> alarms; ///< ticks where a false alarm began
};

/// The events of a per-tick state trace (state[i] == 2: the arm is in Collision at tick i;
/// fault_state: no measurement)
/// against the labels of the same ticks. A collision [b, e) is found at the first tick k in [b,
/// e + explain_ticks) with state 2. An alarm is a tick where the state becomes 2 outside every
/// [b, e + explain_ticks + hold_ticks).
inline DetectionEvents detection_events(std::span<const std::uint8_t> label,
                                        std::span<const std::uint8_t> state,
                                        const DetectionRules& rules = {}) {
  const std::size_t n = label.size();
  if (state.size() != n)
    throw std::invalid_argument("cacc::eval::detection_events: label and state differ in length");
  DetectionEvents ev;
  ev.collisions = collision_episodes(label);
  std::vector<std::uint8_t> explained(n, 0);
  for (const Episode& ep : ev.collisions) {
    const std::size_t until = std::min(n, ep.end + rules.explain_ticks);
    std::ptrdiff_t at = -1;
    for (std::size_t k = ep.begin; k < until && at < 0; ++k)
      if (state[k] == 2) at = std::ptrdiff_t(k);
    ev.detected_at.push_back(at);
    std::fill(explained.begin() + std::ptrdiff_t(ep.begin),
              explained.begin() + std::ptrdiff_t(std::min(n, until + rules.hold_ticks)), 1);
  }
  for (std::size_t i = 0; i < n; ++i)
    if (state[i] == 2 && (i == 0 || state[i - 1] != 2) && !explained[i]) ev.alarms.push_back(i);
  return ev;
}

/// Scores the events of a trace (detection_events of its labels and states at these ticks):
/// recall, each found collision's delay time_ms[k] - time_ms[b], false alarms; minutes: the
/// trace's time span (first to last tick, one tick included).
inline Detection detect(std::span<const std::int64_t> time_ms, const DetectionEvents& ev) {
  const std::size_t n = time_ms.size();
  for (const Episode& ep : ev.collisions)
    if (ep.end > n) throw std::invalid_argument("cacc::eval::detect: events past the trace");
  Detection d;
  d.collisions = ev.collisions.size();
  for (std::size_t c = 0; c < ev.collisions.size(); ++c)
    if (ev.detected_at[c] >= 0)
      d.delays.push_back(
          float(time_ms[std::size_t(ev.detected_at[c])] - time_ms[ev.collisions[c].begin]));
  d.alarms = ev.alarms.size();
  if (n > 0) d.minutes = double(time_ms.back() - time_ms.front() + 1) / 60000.0;
  return d;
}

/// Scores a per-tick state trace: detect(time_ms, detection_events(label, state, rules)).
inline Detection detect(std::span<const std::int64_t> time_ms, std::span<const std::uint8_t> label,
                        std::span<const std::uint8_t> state, const DetectionRules& rules = {}) {
  if (label.size() != time_ms.size() || state.size() != time_ms.size())
    throw std::invalid_argument("cacc::eval::detect: time, label and state differ in length");
  return detect(time_ms, detection_events(label, state, rules));
}

/// One labelled collision scored on windowed decisions.
struct WindowHit {
  std::int64_t onset_ms = 0;
  std::int64_t duration_ms = 0; ///< its samples times the sample period
  /// The decision point of the first window that called it, none: missed.
  std::optional<std::int64_t> window_ms;
  std::int64_t tail_ms = 0; ///< from a decision point to its window's end
  /// From the onset to when that window was complete (its decision point + tail_ms).
  std::int64_t delay_ms() const { return *window_ms + tail_ms - onset_ms; }
};

/// Where a windowed classifier is asked: decision points first_ms, first_ms + step_ms, ... up to
/// last_ms.
struct DecisionGrid {
  std::int64_t first_ms = 0, last_ms = 0, step_ms = 1;
};

/// Each of `episodes` (collision_episodes of the log's labels; time_ms its stamps, period_ms its
/// sample period) against a classifier called at the decision points of `grid`: found by the
/// first decision point in [onset, end + tail_ms) where calls(ms) says Collision (windows still
/// overlap the collision until tail_ms after it ends). calls is asked in time order and only
/// until the collision is found.
template <class Calls>
std::vector<WindowHit> window_detections(std::span<const Episode> episodes,
                                         std::span<const std::int64_t> time_ms,
                                         std::int64_t period_ms, std::int64_t tail_ms,
                                         const DecisionGrid& grid, Calls&& calls) {
  if (grid.step_ms < 1) throw std::invalid_argument("cacc::eval::window_detections: step < 1 ms");
  std::vector<WindowHit> out;
  for (const Episode& ep : episodes) {
    if (ep.begin >= ep.end || ep.end > time_ms.size())
      throw std::invalid_argument("cacc::eval::window_detections: an episode past the log");
    WindowHit h;
    h.onset_ms = time_ms[ep.begin];
    h.duration_ms = duration_ms(ep, time_ms, period_ms);
    h.tail_ms = tail_ms;
    const std::int64_t until = std::min(h.onset_ms + h.duration_ms + tail_ms, grid.last_ms + 1);
    // the first decision point at or after the onset
    std::int64_t ms = grid.first_ms;
    if (ms < h.onset_ms) ms += (h.onset_ms - ms + grid.step_ms - 1) / grid.step_ms * grid.step_ms;
    for (; ms < until && !h.window_ms; ms += grid.step_ms)
      if (calls(ms)) h.window_ms = ms;
    out.push_back(h);
  }
  return out;
}

/// The share of windows whose true class is not Collision (2) that were called Collision: the
/// windowed false-alarm rate (0 when there is none).
inline double quiet_window_alarm_rate(std::span<const std::uint8_t> truth,
                                      std::span<const std::uint8_t> called) {
  if (truth.size() != called.size())
    throw std::invalid_argument("cacc::eval::quiet_window_alarm_rate: lengths differ");
  std::size_t quiet = 0, alarms = 0;
  for (std::size_t i = 0; i < truth.size(); ++i)
    if (truth[i] != 2) ++quiet, alarms += called[i] == 2;
  return quiet ? double(alarms) / double(quiet) : 0.0;
}

} // namespace cacc::eval
