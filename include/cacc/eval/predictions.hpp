#pragma once
/// \file
/// Predictions as a program reports them: one row per classified input (an image, a tensor, a
/// log's window) with its probabilities, the class called and, where known, the true class; the
/// counts per class and the accuracy over the labelled rows; the per-prediction wall times'
/// figures; and the arm state per tick of the real-time loop counted against the labels.
#include "cacc/eval/detection.hpp"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

namespace cacc::eval {

struct Prediction {
  std::string name;
  std::vector<float> p;
  int truth = -1;            ///< -1: unknown
  std::int64_t time_ms = -1; ///< a log's window: its decision point (-1: an image or a tensor)
  int joint = -1;            ///< a log's window: its joint id
  /// The class called when it is not the argmax (a log's windows at the model's Collision
  /// probability, as the loop calls them); -1: the argmax.
  int called = -1;
  int predicted() const {
    return called >= 0 ? called : int(std::max_element(p.begin(), p.end()) - p.begin());
  }
};

/// Count per class, and the accuracy over the rows whose true class is known.
struct PredictionCounts {
  std::size_t predictions = 0, known = 0, right = 0;
  std::vector<std::size_t> count; ///< per class
  PredictionCounts(std::span<const Prediction> rows, std::size_t classes)
      : predictions(rows.size()), count(classes, 0) {
    for (const auto& r : rows) {
      ++count[std::size_t(r.predicted())];
      if (r.truth >= 0) ++known, right += r.truth == r.predicted();
    }
  }
  double accuracy() const { return known ? double(right) / double(known) : NAN; }
};

/// Per-prediction wall times in ms: the first (it pays for warming up) apart from the median
/// and maximum of the following ones (NaN when there are none).
struct TimingFigures {
  double first = NAN, following_median = NAN, following_max = NAN;
};
/// The figures of wall times `us` (microseconds, in the order they were taken).
inline TimingFigures timing_figures(std::span<const double> us) {
  TimingFigures f;
  if (us.empty()) return f;
  std::vector<double> rest(us.begin() + 1, us.end());
  std::sort(rest.begin(), rest.end());
  f.first = us[0] / 1e3;
  if (!rest.empty())
    f.following_median = rest[rest.size() / 2] / 1e3, f.following_max = rest.back() / 1e3;
  return f;
}

/// The loop's arm state per tick (0 No Contact, 1 Contact, 2 Collision; fault_state: a sensor
/// fault, counted apart and never right) counted, and against the labels of the same ticks (a
/// label above 2, Contact and Collision, counts as Collision).
struct StateCounts {
  std::size_t count[3] = {0, 0, 0};
  std::size_t fault = 0; ///< ticks in fault_state
  std::size_t right = 0, ticks = 0;
  bool labelled = false;
  double accuracy() const { return labelled && ticks ? double(right) / double(ticks) : NAN; }
};
inline StateCounts state_counts(std::span<const std::uint8_t> state,
                                std::span<const std::uint8_t> label) {
  StateCounts s;
  s.ticks = state.size();
  s.labelled = !label.empty();
  for (std::size_t i = 0; i < state.size(); ++i) {
    if (state[i] == fault_state) {
      ++s.fault;
      continue;
    }
    ++s.count[std::min<int>(state[i], 2)];
    if (s.labelled) s.right += std::min<int>(label[i], 2) == state[i];
  }
  return s;
}

} // namespace cacc::eval
