#pragma once
/// \file
/// Windows of a torque log, as the thesis cut them: the window for millisecond ms holds the samples
/// with time_ms in [ms - lead, ms - lead + length) (lead 50, length 100: centred on ms, as
/// read_data.create_predict_images did). Its label is the label of the sample at ms (the decision
/// point; docs/dataset-format.md).
#include "cacc/core/error.hpp"
#include "cacc/core/parse.hpp"
#include "cacc/io/log_file.hpp"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <span>
#include <string>
#include <vector>

namespace cacc::data {

/// The window length every model of cacc sees, whatever the log's rate: 100 ms.
inline constexpr int window_ms = 100;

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
};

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
inline WindowSpec window_spec_at(double rate_hz, long long lead_ms, const std::string& where) {
  const int period = window_period_ms(rate_hz);
  if (period == 0)
    throw Error(no_window_rate(where + ": " + rate_str(rate_hz)) +
                "; resample the log: cacc-convert --resample-hz 1000");
  WindowSpec s{window_ms / period, 0, period};
  if (lead_ms < 0 || lead_ms >= window_ms || lead_ms % period != 0)
    throw Error(where + ": a window lead of " + std::to_string(lead_ms) +
                " ms is not a whole number of samples in [0, " + std::to_string(window_ms) +
                ") ms at " + rate_str(rate_hz));
  s.lead = int(lead_ms / period);
  return s;
}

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

/// The window of a model or dataset: its `sample_rate_hz` (absent: 1000) and `window_lead` (ms;
/// absent: 50, the thesis's centred windows) metadata.
inline WindowSpec window_spec_of(const std::map<std::string, std::string>& metadata,
                                 const std::string& where = "metadata") {
  double rate = window_rate_hz;
  if (const auto it = metadata.find("sample_rate_hz"); it != metadata.end()) {
    rate = parse_real(it->second, where + ": sample_rate_hz");
    if (window_period_ms(rate) == 0)
      throw Error(no_window_rate(where + ": sample_rate_hz " + it->second));
  }
  long long lead = 50;
  if (const auto it = metadata.find("window_lead"); it != metadata.end()) {
    lead = parse_integer(it->second, where + ": window_lead");
    if (lead < 0 || lead >= window_ms)
      throw Error(where + ": window_lead " + it->second + " is not in [0, " +
                  std::to_string(window_ms) + ")");
  }
  return window_spec_at(rate, lead, where);
}

/// The range of decision points [first, last] whose windows the log holds.
inline std::pair<std::int64_t, std::int64_t> window_range(const io::TorqueLog& log,
                                                          const WindowSpec& spec) {
  return {log.time_ms.front() + spec.lead_ms(), log.time_ms.back() - spec.tail_ms()};
}

} // namespace cacc::data
