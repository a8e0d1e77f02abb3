#pragma once
/// \file
/// The paced loop driver: a recorded log's samples through a streaming classifier, one sample a
/// tick, as a control loop would feed it. Paced, the ticks keep absolute deadlines at the log's
/// rate (CLOCK_MONOTONIC and clock_nanosleep, as a 1 kHz loop does); unpaced, they run back to
/// back. Per tick it records the time push() took, the arm state, each classified joint's class
/// and Collision probability, and whether a sensor fault was in the window; a deadline miss is,
/// paced, a tick that ended after the next one was due and, unpaced, one that took longer than a
/// sample period. Everything it records is allocated before the first tick; the ticks allocate
/// nothing (the hooks around them can count that: realtime/counting_allocator.hpp).
#include "cacc/dsp/window_spec.hpp"

#include <time.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <span>
#include <stdexcept>
#include <vector>

namespace cacc::rt {

/// What the loop did on each tick.
struct ReplayRun {
  std::vector<float> latency_us;   ///< per tick
  std::vector<std::uint8_t> state; ///< debounced arm state per tick
  std::vector<std::int8_t> cls;    ///< per tick and joint: the class of its window, -1: none
  std::vector<float> p_collision;  ///< per tick and joint: its Collision probability
  /// per tick: a sensor fault (a held non-finite sample) inside a window it classified; the state
  /// of such a tick is the classification of held values, not a measurement
  std::vector<std::uint8_t> fault;
  long fault_ticks = 0;
  long allocations = 0; ///< what the `after` hook returned (e.g. heap allocations in the ticks)
  long deadline_misses = 0;
};

namespace detail {
inline std::int64_t ns(const timespec& t) noexcept {
  return std::int64_t(t.tv_sec) * 1'000'000'000 + t.tv_nsec;
}
} // namespace detail

/// Feeds tau (ticks x clf.active_joints() samples, a tick's joints adjacent) to clf at rate_hz,
/// one row a tick; ReplayRun's per-joint records have as many joints. `before()` runs just before
/// the first tick and `after()` (returning a count, kept as ReplayRun::allocations) just after the
/// last.
template <class Clf, class Before, class After>
ReplayRun replay(Clf& clf, std::span<const double> tau, double rate_hz, bool paced, Before before,
                 After after) {
  const std::size_t J = std::size_t(clf.active_joints());
  std::array<double, std::size_t(Clf::joints)> row{}; // a tick's values (the rest unread)
  if (tau.size() % J) throw std::invalid_argument("cacc::rt::replay: not whole ticks of samples");
  if (!(rate_hz > 0) || !std::isfinite(rate_hz))
    throw std::invalid_argument("cacc::rt::replay: the rate must be above 0 Hz");
  const std::size_t n = tau.size() / J;
  ReplayRun r;
  r.latency_us.assign(n, 0.0f);
  r.state.assign(n, 0);
  r.fault.assign(n, 0);
  r.cls.assign(n * J, -1);
  r.p_collision.assign(n * J, 0.0f);
  const long period_ns = std::lround(1e9 / rate_hz);
  timespec next{};
  clock_gettime(CLOCK_MONOTONIC, &next);
  long misses = 0, faults = 0;
  before();
  for (std::size_t i = 0; i < n; ++i) {
    if (paced) {
      next.tv_nsec += period_ns;
      while (next.tv_nsec >= 1'000'000'000) next.tv_nsec -= 1'000'000'000, ++next.tv_sec;
      clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &next, nullptr);
    }
    std::copy_n(tau.data() + i * J, J, row.begin());
    timespec a{}, b{};
    clock_gettime(CLOCK_MONOTONIC, &a);
    const auto t = clf.push(row);
    clock_gettime(CLOCK_MONOTONIC, &b);
    const std::int64_t took = detail::ns(b) - detail::ns(a);
    r.latency_us[i] = float(double(took) / 1e3);
    // Paced: the tick must end before the next one starts; unpaced: within one period.
    misses += paced ? detail::ns(b) > detail::ns(next) + period_ns : took > period_ns;
    r.state[i] = std::uint8_t(t.state);
    r.fault[i] = t.fault;
    faults += t.fault;
    for (int c = 0, j = t.classified_joint; c < t.classified; ++c, j = (j + 1) % int(J)) {
      r.cls[i * J + std::size_t(j)] = std::int8_t(clf.joint_class(j));
      const auto p = clf.probabilities(j);
      // (a two-class network's outputs are No Contact and Collision)
      for (std::size_t k = p.size() == 2 ? 1 : 2; k < p.size(); ++k)
        r.p_collision[i * J + std::size_t(j)] += p[k];
    }
  }
  r.allocations = after();
  r.deadline_misses = misses;
  r.fault_ticks = faults;
  return r;
}

/// replay() without hooks.
template <class Clf>
ReplayRun replay(Clf& clf, std::span<const double> tau, double rate_hz, bool paced) {
  return replay(
      clf, tau, rate_hz, paced, [] {}, [] { return 0L; });
}

/// The share of the run's window classifications (each of `joints` per tick) that match the
/// label at their window's decision point (a label above 2, Contact and Collision, as
/// Collision); NaN when nothing was classified or the log is unlabelled. Windows of `spec`.
inline double window_accuracy(const ReplayRun& r, std::span<const std::uint8_t> label,
                              const dsp::WindowSpec& spec, std::size_t joints) {
  std::size_t ok = 0, windows = 0;
  for (std::size_t i = 0; i < r.state.size() && !label.empty(); ++i)
    for (std::size_t j = 0; j < joints; ++j) {
      const int c = r.cls[i * joints + j];
      if (c < 0) continue;
      const std::size_t point = i + 1 - std::size_t(spec.length) + std::size_t(spec.lead);
      ok += c == (label[point] > 2 ? 2 : label[point]), ++windows;
    }
  return windows ? double(ok) / double(windows) : NAN;
}

} // namespace cacc::rt
