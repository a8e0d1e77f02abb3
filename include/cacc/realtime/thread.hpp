#pragma once
/// \file
/// What a control loop's thread does once, before its first tick, so that the kernel runs it on
/// time (docs/realtime.md): lock the process's memory (no page fault in a tick), pre-fault a
/// stack, keep malloc from giving memory back, pin the thread to a CPU and give it a SCHED_FIFO
/// priority. Linux (POSIX plus sched_setaffinity); hand-written because it is a handful of
/// system calls in a fixed order, each of whose failures must say which right is missing.
///
/// Nothing here is called in a tick; apply_realtime allocates nothing and throws nothing, so it
/// suits a program built without exceptions too.
#include <errno.h>
#include <malloc.h>
#include <pthread.h>
#include <sched.h>
#include <sys/mman.h>
#include <sys/resource.h>
#include <unistd.h>

#include <cstddef>
#include <cstdio>
#include <cstring>
#include <string>

namespace cacc::rt {

struct RealtimeSetup {
  int priority = 0;        ///< SCHED_FIFO priority 1..99; 0 leaves the scheduling as it is
  int cpu = -1;            ///< pin the calling thread to this CPU; -1 leaves its affinity
  bool lock_memory = true; ///< mlockall(MCL_CURRENT | MCL_FUTURE) and malloc kept from trimming
  std::size_t stack_prefault = 256 * 1024; ///< bytes of stack touched now, not in a tick
};

/// What apply_realtime did, or the step that failed and its errno.
struct RealtimeResult {
  const char* failed = nullptr; ///< "mlockall", "sched_setaffinity", "sched_setscheduler"; null: ok
  int error = 0;                ///< errno of the failed step
  int priority = 0, cpu = -1;   ///< what was asked
  bool memory_locked = false;
  explicit operator bool() const noexcept { return failed == nullptr; }

  /// One line: what failed, why, and what gives the right (not for a tick: it allocates).
  std::string message() const {
    if (!failed) return "ok";
    std::string m = std::string(failed) + " failed (" + std::strerror(error) + ")";
    // The soft limit of a resource, `unit` of it per count, as ulimit shows it.
    const auto limit = [](int resource, rlim_t unit, const char* suffix) {
      rlimit r{};
      getrlimit(resource, &r);
      return r.rlim_cur == RLIM_INFINITY ? std::string("unlimited")
                                         : std::to_string(r.rlim_cur / unit) + suffix;
    };
    if (std::strcmp(failed, "sched_setscheduler") == 0 && error == EPERM) {
      m += ": SCHED_FIFO priority " + std::to_string(priority) +
           " needs root, CAP_SYS_NICE (setcap cap_sys_nice+ep BINARY) or an rtprio limit of at "
           "least " +
           std::to_string(priority) + " (ulimit -r is " + limit(RLIMIT_RTPRIO, 1, "") +
           "; /etc/security/limits.conf)";
    } else if (std::strcmp(failed, "mlockall") == 0 && (error == ENOMEM || error == EPERM)) {
      m += ": locking the process's memory needs CAP_IPC_LOCK or a locked-memory limit above "
           "its size (ulimit -l is " +
           limit(RLIMIT_MEMLOCK, 1024, " KiB") + "; /etc/security/limits.conf)";
    } else if (std::strcmp(failed, "sched_setaffinity") == 0) {
      m += ": CPU " + std::to_string(cpu) +
           " is not one this process may run on (the machine has " +
           std::to_string(sysconf(_SC_NPROCESSORS_ONLN)) + " online)";
    }
    return m;
  }
};

namespace detail {
/// Touches `bytes` of the stack so that its pages are mapped (and, locked, stay) before a tick.
[[gnu::noinline]] inline void prefault_stack(std::size_t bytes) noexcept {
  constexpr std::size_t chunk = 16 * 1024;
  unsigned char buf[chunk];
  // The deeper frames first, so that this frame is live across the call (no tail call reusing it).
  if (bytes > chunk) prefault_stack(bytes - chunk);
  for (std::size_t i = 0; i < chunk; i += 512) buf[i] = 0;
  asm volatile("" : : "r"(buf) : "memory"); // the writes happen: buf escapes here
}
} // namespace detail

/// Applies `s` to the calling thread (the scheduling and affinity) and process (the memory), in
/// the order that keeps a failure harmless: memory, CPU, then priority. Stops at the first step
/// that fails and says which.
inline RealtimeResult apply_realtime(const RealtimeSetup& s) noexcept {
  RealtimeResult r;
  r.priority = s.priority, r.cpu = s.cpu;
  auto fail = [&](const char* step, int err) {
    r.failed = step, r.error = err;
    return r;
  };
  if (s.lock_memory) {
    if (mlockall(MCL_CURRENT | MCL_FUTURE) != 0) return fail("mlockall", errno);
    // Freed memory stays mapped (and locked), and large blocks come from the locked heap.
    mallopt(M_TRIM_THRESHOLD, -1);
    mallopt(M_MMAP_MAX, 0);
    r.memory_locked = true;
  }
  if (s.stack_prefault) detail::prefault_stack(s.stack_prefault);
  if (s.cpu >= 0) {
    if (s.cpu >= CPU_SETSIZE) return fail("sched_setaffinity", EINVAL);
    cpu_set_t set;
    CPU_ZERO(&set);
    CPU_SET(s.cpu, &set);
    if (sched_setaffinity(0, sizeof set, &set) != 0) return fail("sched_setaffinity", errno);
  }
  if (s.priority != 0) {
    if (s.priority < sched_get_priority_min(SCHED_FIFO) ||
        s.priority > sched_get_priority_max(SCHED_FIFO))
      return fail("sched_setscheduler", EINVAL);
    sched_param p{};
    p.sched_priority = s.priority;
    // pthread_setschedparam returns the error instead of setting errno.
    if (const int e = pthread_setschedparam(pthread_self(), SCHED_FIFO, &p); e != 0)
      return fail("sched_setscheduler", e);
  }
  return r;
}

/// Back to normal scheduling and unlocked memory, for the work after a loop.
inline void leave_realtime() noexcept {
  sched_param p{};
  pthread_setschedparam(pthread_self(), SCHED_OTHER, &p);
  munlockall();
}

} // namespace cacc::rt
