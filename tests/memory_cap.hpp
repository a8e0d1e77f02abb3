#pragma once
// Runs a piece of a test in a child process whose address space (RLIMIT_AS) is capped a given
// number of bytes above what it uses at the fork: how code behaves short of memory (ulimit -v).
// Not meaningful under the sanitizers, whose shadow memory fits no cap.
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstddef>
#include <cstdlib>
#include <fstream>
#include <functional>

namespace cacc::test {

/// The child's wait status after running f (its return value the exit code) under the cap.
inline int wait_status_under_cap(std::size_t extra_bytes, const std::function<int()>& f) {
  const pid_t child = ::fork();
  if (child < 0) return -1;
  if (child == 0) {
    std::ifstream statm("/proc/self/statm");
    std::size_t pages = 0;
    statm >> pages;
    const rlim_t cap = rlim_t(pages) * rlim_t(::sysconf(_SC_PAGESIZE)) + rlim_t(extra_bytes);
    const rlimit lim{cap, cap};
    ::setrlimit(RLIMIT_AS, &lim);
    std::_Exit(f());
  }
  int status = 0;
  ::waitpid(child, &status, 0);
  return status;
}

} // namespace cacc::test
