#pragma once
// Running the built programs from a test: their exit status and output, and a scratch directory.
#include <boost/test/unit_test.hpp>

#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <string>

namespace cacc::test {

struct Result {
  int status = -1;
  std::string output; // stdout and stderr
};

Result run(const std::string& args) {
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

std::size_t lines(const std::string& s) {
  return std::size_t(std::count(s.begin(), s.end(), '\n'));
}

struct TempDir {
  std::filesystem::path path =
      std::filesystem::temp_directory_path() / ("cacc-cli-" + std::to_string(::getpid()));
  TempDir() { std::filesystem::create_directories(path); }
  ~TempDir() { std::filesystem::remove_all(path); }
  std::string operator/(const std::string& f) const { return (path / f).string(); }
};

} // namespace cacc::test
