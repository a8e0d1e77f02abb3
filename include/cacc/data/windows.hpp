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

struct WindowSpec {
  int length = 100; ///< samples
  int lead = 50;    ///< samples before the decision point
};

/// Copies the window of column `col` for millisecond `ms` into out (spec.length values).
/// Throws when the log does not hold the whole window.
inline void window_at(const io::TorqueLog& log, std::size_t col, std::int64_t ms,
                      const WindowSpec& spec, std::span<double> out) {
  const std::size_t first = log.index_at(ms - spec.lead);
  if (ms - spec.lead < log.time_ms.front() || first + std::size_t(spec.length) > log.samples() ||
      log.time_ms[first + std::size_t(spec.length) - 1] != ms - spec.lead + spec.length - 1)
    throw Error("the window for " + std::to_string(ms) + " ms needs samples from " +
                std::to_string(ms - spec.lead) + " to " +
                std::to_string(ms - spec.lead + spec.length - 1) + " ms; the log covers " +
                std::to_string(log.time_ms.front()) + " to " + std::to_string(log.time_ms.back()) +
                " ms without gaps there");
  for (int k = 0; k < spec.length; ++k) out[std::size_t(k)] = log.at(first + std::size_t(k), col);
}

/// The rate every window, representation and model of cacc is made for: 100 samples are 100 ms.
inline constexpr double window_rate_hz = 1000;

/// Refuses a log sampled at another rate than the windows', naming both rates and the remedy
/// (windows of 100 samples of a 500 Hz log would be 200 ms, and every spectrum bin would move).
inline void check_rate(const io::TorqueLog& log, const std::string& where) {
  if (std::abs(log.sample_rate_hz - window_rate_hz) <= 1e-6 * window_rate_hz) return;
  char rate[32];
  std::snprintf(rate, sizeof rate, "%g", log.sample_rate_hz);
  throw Error(where + ": sampled at " + rate +
              " Hz, but cacc's windows and models are 100 "
              "samples at 1000 Hz (100 ms); resample it: cacc-convert --input " +
              where + " --resample-hz 1000 --out LOG.h5");
}

/// The window of a model: its `window_lead` metadata (absent: the thesis's centred windows).
inline WindowSpec window_spec_of(const std::map<std::string, std::string>& metadata,
                                 const std::string& where = "metadata") {
  WindowSpec s;
  if (const auto it = metadata.find("window_lead"); it != metadata.end()) {
    const long long lead = parse_integer(it->second, where + ": window_lead");
    if (lead < 0 || lead >= s.length)
      throw Error(where + ": window_lead " + it->second + " is not in [0, " +
                  std::to_string(s.length) + ")");
    s.lead = int(lead);
  }
  return s;
}

/// The range of decision points [first, last] whose windows the log holds.
inline std::pair<std::int64_t, std::int64_t> window_range(const io::TorqueLog& log,
                                                          const WindowSpec& spec) {
  return {log.time_ms.front() + spec.lead, log.time_ms.back() - (spec.length - spec.lead - 1)};
}

} // namespace cacc::data
