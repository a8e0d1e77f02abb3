#pragma once
/// \file
/// Flags every app that reads a torque log shares: --signal, --columns, --hold-nan; and the check
/// that the log is at the rate of the windows it is cut into (a model's, else cacc's 1 kHz).
#include "cacc/data/windows.hpp"
#include "cacc/io/log_file.hpp"

#include <CLI/CLI.hpp>

namespace cacc::cli {

struct LogFlags {
  io::LogReadOptions options;
  bool hold_nan = false;
  /// The log goes to the real-time loop: with --hold-nan its NaN/Inf stay in it, for the loop
  /// holds them itself and reports those ticks as sensor faults (LoopRun::fault).
  bool for_loop = false;
  void add(CLI::App& app) {
    app.add_option("--signal", options.signal, "dataset holding the torques [samples, joints]")
        ->capture_default_str();
    app.add_option("--columns", options.columns, "keep only these columns of the signal (indices)");
    app.add_flag("--hold-nan", hold_nan,
                 "replace NaN/Inf torques by the last finite value (the real-time loop holds "
                 "them itself and reports those ticks as sensor faults)");
  }
  /// The log, refused unless it is sampled at `rate_hz` (`whose` windows: "the model's"; empty:
  /// cacc's).
  io::TorqueLog read(const std::string& path, double rate_hz = data::window_rate_hz,
                     const std::string& whose = {}) {
    io::TorqueLog log = read_any_rate(path);
    data::check_rate(log, path, rate_hz, whose);
    return log;
  }
  /// The log at whatever rate it has (cacc-dataset cuts windows at the logs' own rate).
  io::TorqueLog read_any_rate(const std::string& path) {
    if (hold_nan) options.non_finite = for_loop ? io::NonFinite::keep : io::NonFinite::hold;
    return io::read_log(path, options);
  }
};

} // namespace cacc::cli
