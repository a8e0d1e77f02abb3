#pragma once
// Running the built programs from a test: their exit status and output, and a scratch directory.
#include "common/files.hpp"

#include <boost/test/unit_test.hpp>

#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <string>

namespace cacc::test {

/// The sanitizer build runs the same programs many times slower (a ThesisNet forward pass: 23 ms
/// against 0.6 ms): its end-to-end tests take the same paths through less data.
#ifdef CACC_SANITIZED
inline constexpr bool sanitized = true;
#else
inline constexpr bool sanitized = false;
#endif

struct Result {
  int status = -1;
  std::string output; // stdout and stderr
};

inline Result run(const std::string& args) {
  const std::string cmd =
      (args.rfind("sh ", 0) == 0 ? args : std::string(CACC_BIN_DIR) + "/" + args) + " 2>&1";
  Result r;
  FILE* p = popen(cmd.c_str(), "r");
  BOOST_REQUIRE(p);
  char buf[4096];
  while (std::size_t n = fread(buf, 1, sizeof buf, p)) r.output.append(buf, n);
  const int st = pclose(p);
  r.status = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
  return r;
}

inline std::size_t lines(const std::string& s) {
  return std::size_t(std::count(s.begin(), s.end(), '\n'));
}

/// d/s<seed>.h5: a simulated log (sensor: "calibrated" or "legacy", docs/simulator.md).
inline void simulate(const TempDir& d, int seed, const std::string& sensor = "calibrated") {
  const auto r = run("cacc-simulate --seed " + std::to_string(seed) + " --sensor " + sensor +
                     " --out " + d / ("s" + std::to_string(seed) + ".h5"));
  BOOST_TEST_REQUIRE(r.status == 0, r.output);
}

} // namespace cacc::test
