#pragma once
// Flags every app that reads a torque log shares: --signal, --columns, --hold-nan.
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
    return io::read_log(path, options);
  }
};

} // namespace cacc::apps
