#pragma once
// cacc-tune's child processes (compiles, trial trainers, latency runs): started with their output
// in a log file, dying with the process that started them (a killed tuner or MPI worker leaves no
// trainer behind), and reported in words.
#include "cacc/core/error.hpp"
#include "cacc/tune/executor.hpp"  // describe_status, tail_of
#include "cacc/tune/toolchain.hpp" // read_text

#include <fcntl.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

namespace cacc::tune {

/// Starts argv (searched in PATH) with stdout and stderr appended to log.
inline pid_t spawn(const std::vector<std::string>& argv, const std::filesystem::path& log) {
  std::vector<char*> args;
  for (const auto& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  const std::string log_path = log.string();
  const pid_t parent = getpid();
  int ready[2];
  if (pipe2(ready, O_CLOEXEC) != 0) throw Error(std::string("pipe: ") + std::strerror(errno));
  const pid_t pid = fork();
  if (pid < 0) throw Error("cannot start " + argv.at(0) + ": " + std::strerror(errno));
  if (pid == 0) { // only async-signal-safe calls until exec
    prctl(PR_SET_PDEATHSIG, SIGKILL);
    if (getppid() != parent) _exit(127);
    // never through a link planted at the log's name
    const int fd = open(log_path.c_str(), O_WRONLY | O_CREAT | O_APPEND | O_NOFOLLOW, 0644);
    if (fd >= 0) dup2(fd, 1), dup2(fd, 2);
    execvp(args[0], args.data());
    const int e = errno;
    (void)!write(ready[1], &e, sizeof e);
    _exit(127);
  }
  close(ready[1]);
  int e = 0;
  ssize_t n;
  while ((n = read(ready[0], &e, sizeof e)) < 0 && errno == EINTR) {
  }
  close(ready[0]);
  if (n == ssize_t(sizeof e)) { // exec failed
    while (waitpid(pid, nullptr, 0) < 0 && errno == EINTR) {
    }
    throw Error("cannot start " + argv[0] + ": " + std::strerror(e));
  }
  return pid;
}

/// Waits for a child (through EINTR); its wait status.
inline int wait_for(pid_t pid) {
  int status = 0;
  while (waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  return status;
}

/// Runs argv to its end with its output in log; the wait status.
inline int run_and_wait(const std::vector<std::string>& argv, const std::filesystem::path& log) {
  std::filesystem::remove(log);
  return wait_for(spawn(argv, log));
}

/// The median a trial trainer's --measure-latency prints, or a negative value if it has none.
inline double parse_latency(const std::string& output) {
  const auto at = output.find("latency_us median=");
  return at == std::string::npos ? -1.0 : std::stod(output.substr(at + 18));
}

} // namespace cacc::tune
