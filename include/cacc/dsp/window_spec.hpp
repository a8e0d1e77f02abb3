#pragma once
/// \file
/// The geometry of a window: 100 ms of a signal at its rate, and the sample its decision point is
/// (docs/dataset-format.md). Plain values, no I/O: the data pipeline cuts logs with it
/// (data/windows.hpp), the real-time loop sizes its buffers with it, a model's recipe records it.
#include "cacc/core/error.hpp"

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <span>
#include <string>
#include <utility>

namespace cacc::dsp {

/// The window length of cacc's models unless a recipe says otherwise (--window-ms): 100 ms.
inline constexpr int window_ms = 100;
/// The fewest samples a window may hold (a spectrum of fewer says little), and the most (the
/// real-time loop's ring buffer).
inline constexpr int min_window_samples = 8, max_window_samples = 128;

/// A window of `length` samples, `period_ms` apart (1: 1 kHz, 2: 500 Hz), whose decision point is
/// its sample number `lead` (0-based): it holds the samples with time_ms in
/// [ms - lead * period_ms, ms + (length - 1 - lead) * period_ms].
struct WindowSpec {
  int length = 100; ///< samples
  int lead = 50;    ///< samples before the decision point
  int period_ms = 1;

  double rate_hz() const noexcept { return 1000.0 / period_ms; }
  int lead_ms() const noexcept { return lead * period_ms; }
  int span_ms() const noexcept { return length * period_ms; } ///< 100
  /// ms from the decision point to the window's last sample.
  int tail_ms() const noexcept { return (length - 1 - lead) * period_ms; }
  bool operator==(const WindowSpec&) const = default;
};

/// The first and last decision points of a log whose samples are stamped time_ms (ascending,
/// not empty) with whole windows of spec around them.
inline std::pair<std::int64_t, std::int64_t> window_range(std::span<const std::int64_t> time_ms,
                                                          const WindowSpec& spec) {
  if (time_ms.empty()) throw Error("window_range: a log without samples");
  return {time_ms.front() + spec.lead_ms(), time_ms.back() - spec.tail_ms()};
}

/// The rates cacc's windows can be cut at: a whole number of milliseconds per sample (time_ms
/// holds whole milliseconds) that divides the 100 ms window (1000, 500, 250, 200, 100, 50, 40, 20
/// or 10 Hz). Returns the period in ms, or 0 for another rate.
inline int window_period_ms(double rate_hz) {
  if (!(rate_hz > 0) || !std::isfinite(rate_hz)) return 0;
  const double period = 1000.0 / rate_hz;
  const long long p = std::llround(period);
  if (p < 1 || std::abs(period - double(p)) > 1e-9 * period || window_ms % p != 0) return 0;
  return int(p);
}

/// "500", "1000": a rate as metadata and messages write it.
inline std::string number_str(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%g", v);
  return b;
}
inline std::string rate_str(double hz) { return number_str(hz) + " Hz"; }

/// The refusal of a rate no window is cut at; `what` names the rate and where it came from
/// ("LOG.h5: 300 Hz", "ds.h5: sample_rate_hz 300").
inline std::string no_window_rate(const std::string& what) {
  return what + " is no rate cacc cuts windows at (a whole number of milliseconds a sample that "
                "divides 100 ms: 1000, 500, 250, 200, 100 Hz, ...)";
}

/// The 100 ms window at `rate_hz` whose decision point is `lead_ms` after its first sample
/// (50: centred, the thesis; 90: causal, 10 ms before its end). Throws naming `where` for a rate
/// no window is cut at or a lead that is not a whole number of samples inside the window.
/// `span_ms` (default 100) is the window's length: a whole number of samples, 8 to 128 of them.
inline WindowSpec window_spec_at(double rate_hz, long long lead_ms, const std::string& where,
                                 int span_ms = window_ms) {
  const int period = window_period_ms(rate_hz);
  if (period == 0)
    throw Error(no_window_rate(where + ": " + rate_str(rate_hz)) +
                "; resample the log: cacc-convert --resample-hz 1000");
  if (span_ms != window_ms) {
    const int n = span_ms % period == 0 ? span_ms / period : 0;
    if (n < min_window_samples || n > max_window_samples)
      throw Error(
          where + ": a window of " + std::to_string(span_ms) + " ms at " + rate_str(rate_hz) +
          " is " +
          (span_ms % period ? "no whole number of samples" : std::to_string(n) + " samples") +
          "; a window holds " + std::to_string(min_window_samples) + " to " +
          std::to_string(max_window_samples) + " (--window-ms)");
  }
  WindowSpec s{span_ms / period, 0, period};
  if (lead_ms < 0 || lead_ms >= span_ms || lead_ms % period != 0)
    throw Error(where + ": a window lead of " + std::to_string(lead_ms) +
                " ms is not a whole number of samples in [0, " + std::to_string(span_ms) +
                ") ms at " + rate_str(rate_hz));
  s.lead = int(lead_ms / period);
  return s;
}

} // namespace cacc::dsp
