#pragma once
// Flags every app that reads a torque log shares: --signal, --columns, --hold-nan; and the check
// that the log is at the windows' rate.
#include "cacc/data/windows.hpp"
#include "cacc/io/log_file.hpp"

#include <CLI/CLI.hpp>

namespace cacc::apps {

struct LogFlags {
  io::LogReadOptions options;
  bool hold_nan = false;
  void add(CLI::App& app) {
    app.add_option("--signal", options.signal, "dataset holding the torques [samples, joints]")
        ->capture_default_str();
    app.add_option("--columns", options.columns, "keep only these columns of the signal (indices)");
    app.add_flag("--hold-nan", hold_nan, "replace NaN/Inf torques by the last finite value");
  }
  io::TorqueLog read(const std::string& path) {
    if (hold_nan) options.non_finite = io::NonFinite::hold;
    io::TorqueLog log = io::read_log(path, options);
    data::check_rate(log, path);
    return log;
  }
};

} // namespace cacc::apps
