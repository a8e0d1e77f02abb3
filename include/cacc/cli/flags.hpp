#pragma once
/// \file
/// The command-line conventions every cacc program shares (apps/ and generators/; CLI11). Not
/// installed: cacc's own programs use it.
/// Flag validators for every app. CLI11's own ranges let NaN through (every comparison with NaN is
/// false) and print their bounds with %f (DBL_MAX in 300 digits); these refuse NaN and infinities,
/// name the flag's value and print bounds as a person writes them.
#include "cacc/core/version.hpp"

#include <CLI/CLI.hpp>

#include <new>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <iostream>
#include <limits>
#include <string>
#include <thread>

namespace cacc::cli {

namespace detail {
inline std::string number_text(double v) {
  if (v == std::numeric_limits<double>::max()) return "any";
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", v);
  return buf;
}
} // namespace detail

/// A finite real number in [lo, hi] (lo excluded when `lo_open`).
inline CLI::Validator real_range(double lo, double hi = std::numeric_limits<double>::max(),
                                 bool lo_open = false) {
  const std::string bounds =
      (lo_open ? "> " : ">= ") + detail::number_text(lo) +
      (hi == std::numeric_limits<double>::max() ? std::string()
                                                : " and <= " + detail::number_text(hi));
  return CLI::Validator(
      [=](std::string& in) -> std::string {
        double v = 0;
        if (!CLI::detail::lexical_cast(in, v)) return "'" + in + "' is not a number";
        if (!std::isfinite(v)) return "'" + in + "' is not a finite number";
        if (v < lo || v > hi || (lo_open && v == lo)) return in + " is not " + bounds;
        return {};
      },
      "NUMBER " + bounds);
}

/// An integer in [lo, hi] (no fraction, no sign wrapped into an unsigned flag).
inline CLI::Validator integer_range(long long lo,
                                    long long hi = std::numeric_limits<long long>::max()) {
  const std::string bounds =
      ">= " + std::to_string(lo) +
      (hi == std::numeric_limits<long long>::max() ? std::string()
                                                   : " and <= " + std::to_string(hi));
  return CLI::Validator(
      [=](std::string& in) -> std::string {
        long long v = 0;
        if (!CLI::detail::lexical_cast(in, v)) return "'" + in + "' is not an integer";
        if (v < lo || v > hi) return in + " is not " + bounds;
        return {};
      },
      "INTEGER " + bounds);
}

namespace detail {
inline std::string& program_name() {
  static std::string name = "cacc";
  return name;
}
/// At exit: what the program printed must have reached standard output. A full disk or a closed
/// pipe behind `> r.json` made an empty file with exit 0, and a scripted safety gate passed on
/// nothing; now it is one line on stderr and exit 1.
inline void check_stdout_at_exit() {
  std::cout.flush();
  const bool failed = !std::cout || std::fflush(stdout) != 0 || std::ferror(stdout);
  if (!failed) return;
  const int err = errno;
  std::fprintf(stderr, "%s: error: standard output: cannot write (%s)\n", program_name().c_str(),
               err ? std::strerror(err) : "write error");
  std::_Exit(1);
}
} // namespace detail

/// An error as a program's one line says it: its message, and for an allocation that failed
/// (std::bad_alloc, whose own text is "std::bad_alloc") what that means.
inline std::string what(const std::exception& e) {
  if (dynamic_cast<const std::bad_alloc*>(&e))
    return "out of memory: the input or the run needs more than this process may have (ulimit "
           "-v, the machine's memory)";
  return e.what();
}

/// What every app's command line has: --version ("cacc X.Y.Z") and errors in one line,
/// "<program>: error: <what> (--help lists the flags)" (CLI11's own message takes two); and a
/// write error on standard output turns the exit status into 1 (detail::check_stdout_at_exit).
inline void standard_flags(CLI::App& app, const char* argv0) {
  app.set_version_flag("--version", std::string("cacc ") + cacc::version);
  std::string name = argv0 ? argv0 : "cacc";
  if (const auto slash = name.rfind('/'); slash != std::string::npos) name = name.substr(slash + 1);
  static const bool registered = [&] {
    detail::program_name() = name;
    return std::atexit(detail::check_stdout_at_exit) == 0;
  }();
  (void)registered;
  app.failure_message([name](const CLI::App*, const CLI::Error& e) {
    return name + ": error: " + e.what() + " (--help lists the flags)\n";
  });
}

/// `--threads N` (1 to 64), defaulting to this machine's cores; `what` says what they run.
inline void threads_flag(CLI::App& app, int& threads, const std::string& what) {
  threads = int(std::clamp(std::thread::hardware_concurrency(), 1u, 64u));
  app.add_option("--threads", threads, what + " (default: the cores)")
      ->check(integer_range(1, 64))
      ->capture_default_str();
}

/// `--merge-gap-ms MS` (0: off) of the programs that score detection on labelled logs
/// (eval::merge_collision_gaps).
inline void merge_gap_flag(CLI::App& app, std::int64_t& ms) {
  ms = 0;
  app.add_option("--merge-gap-ms", ms,
                 "score collisions whose labels are at most this far apart (last sample of one to "
                 "the first of the next) as one: real logs' labels flicker (0: as labelled)")
      ->check(integer_range(0, 100000000))
      ->capture_default_str();
}

inline CLI::Validator positive_real() {
  return real_range(0, std::numeric_limits<double>::max(), true);
}
inline CLI::Validator non_negative_real() { return real_range(0); }

} // namespace cacc::cli
