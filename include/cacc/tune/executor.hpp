#pragma once
/// \file
/// Where a search's trials run: one interface for every backend (docs/tuning.md, "Backends").
/// A search hands an executor one Job per trial: build the trial's candidate first if nobody has,
/// measure its batch-1 latency if nobody has (and give up on it over the budget), then train. The
/// executor reports back in Events, as each step ends, so that a candidate one trial built is
/// ready for the others as soon as it is. `cacc-tune`'s backends are in apps/tune/: child processes
/// on this machine (local_executor.hpp) and MPI worker ranks (mpi.hpp); the tests drive a search
/// with a scripted one, without processes.
#include "cacc/core/machine.hpp"

#include <signal.h>
#include <sys/wait.h>

#include <algorithm>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <optional>
#include <string>
#include <vector>

namespace cacc::tune {

/// A program to run, its output appended to a log.
struct Command {
  std::vector<std::string> argv;
  std::string log;
};

/// A candidate's compile and link: the compile writes `object`, the link `tmp`, renamed to
/// `binary` when it succeeded (and the object removed).
struct Build {
  Command compile, link;
  std::string object, tmp, binary;
};

/// One trial's work.
struct Job {
  int trial = -1;
  std::optional<Build> build;     ///< its candidate is not built yet: build it first
  std::optional<Command> latency; ///< its latency is not known yet: measure it (--measure-latency)
  Command train;                  ///< without --threads: the executor adds it
  double budget_us = 0;           ///< latency budget (0: none): over it the trial is rejected
  int threads = 0;                ///< per trial (0: the executor's share of the cores)
  double timeout_s = 0;           ///< training time limit (0: none)
};

/// A step of a job that ended. Each job ends with one of rejected, trained or lost, or with a
/// failed built or measured.
struct Event {
  enum Kind {
    built,    ///< status, seconds (failed: status != 0; the job ends)
    measured, ///< latency_us, seconds (failed: error set; the job ends)
    rejected, ///< over the budget; the job ends
    trained,  ///< status (a wait status), seconds, timed_out; the job ends
    lost,     ///< the job's runner is gone (error says why); the job ends, the trial may rerun
  } kind = built;
  int trial = -1;
  int status = 0;
  double seconds = 0, latency_us = -1;
  double peak_rss_mb = -1; ///< trained: the trainer's peak resident memory (-1: not known)
  bool timed_out = false;
  std::string error; ///< lost, failed measured; trained: what ended it, when more than its status

  Event() = default;
  Event(Kind k, int trial_id, int wait_status = 0, double s = 0, double us = -1)
      : kind(k), trial(trial_id), status(wait_status), seconds(s), latency_us(us) {}
};

class Executor {
public:
  virtual ~Executor() = default;
  /// Trials it trains at once (MPI: the workers still there).
  virtual int slots() const = 0;
  /// Slots with nothing to do that could build a candidate meanwhile (the search proposes that
  /// many more trials while others wait for a candidate being built). Local: none, builds have
  /// their own lane.
  virtual int idle() const = 0;
  /// Whether it takes a job now, one that builds its candidate first or one that does not (local:
  /// a build while the slots train, a built one when a slot is free).
  virtual bool can_start(bool builds) const = 0;
  virtual void start(Job job) = 0;
  /// The steps that ended since the last call; waits up to about 50 ms when none has.
  virtual std::vector<Event> poll() = 0;
  /// Stops every job now (an interrupted search).
  virtual void interrupt() = 0;
  /// Where its time went, lines for the report (MPI: per worker).
  virtual std::vector<std::string> report(double wall_seconds) const = 0;
};

/// A wait status in words ("exit code 1", "killed by signal Killed").
inline std::string describe_status(int status) {
  if (WIFEXITED(status)) return "exit code " + std::to_string(WEXITSTATUS(status));
  if (WIFSIGNALED(status)) return std::string("killed by signal ") + strsignal(WTERMSIG(status));
  return "ended abnormally";
}

/// The kernel's count of out-of-memory kills since boot (/proc/vmstat's oom_kill; -1: unknown).
inline long oom_kills() {
  std::ifstream is("/proc/vmstat");
  std::string key;
  for (long v; is >> key >> v;)
    if (key == "oom_kill") return v;
  return -1;
}

/// How a training process ended, in words: describe_status, or, for a SIGKILL while the kernel's
/// out-of-memory count went from `oom_before` to `oom_after`, that the OOM killer ended it (with
/// its peak resident memory when known).
inline std::string describe_training_end(int status, long oom_before, double peak_rss_mb,
                                         long oom_after = oom_kills()) {
  if (WIFSIGNALED(status) && WTERMSIG(status) == SIGKILL && oom_before >= 0 &&
      oom_after > oom_before) {
    std::string s = "out of memory: killed by the kernel's OOM killer";
    if (peak_rss_mb > 0) {
      char b[64];
      std::snprintf(b, sizeof b, " at %.0f MB resident", peak_rss_mb);
      s += b;
    }
    return s + " (a smaller --batch-size, fewer --jobs, or a smaller shape)";
  }
  return describe_status(status);
}

/// `--max-memory-mb` for one of `sharing` trials training at once on this machine: 90 % of its
/// memory split evenly (empty: unknown), so that a trial that would not fit beside the others
/// refuses up front instead of being killed by the kernel halfway.
inline std::vector<std::string> memory_share_flags(int sharing) {
  const std::size_t bytes = machine_memory();
  if (bytes == 0) return {};
  char b[32];
  std::snprintf(b, sizeof b, "%.0f", 0.9 * double(bytes) / 1e6 / double(std::max(sharing, 1)));
  return {"--max-memory-mb", b};
}

/// The last n lines of a log (what a failure report shows).
inline std::string tail_of(const std::filesystem::path& p, int n = 6);

/// Why a step of a trial failed, in words: how its process ended (describe_status) and its last
/// output line; for a process that exited 0 without printing what the step reads from it
/// (`expected`, e.g. "a 'latency_us median=' line"), that. Never "exit code 0:" and nothing.
/// "its last line: ..." of a step's log, or "it printed nothing (LOG)".
inline std::string last_output(const std::filesystem::path& log) {
  const std::string last = tail_of(log, 1);
  return last.empty() ? "it printed nothing (" + log.string() + ")" : "its last line: " + last;
}

inline std::string failure_text(int status, const std::filesystem::path& log,
                                const std::string& expected = {}) {
  const std::string output = last_output(log);
  if (WIFEXITED(status) && WEXITSTATUS(status) == 0)
    return "exit code 0 without " + (expected.empty() ? std::string("a result") : expected) + "; " +
           output;
  return describe_status(status) + "; " + output;
}

inline std::string tail_of(const std::filesystem::path& p, int n) {
  std::ifstream is(p);
  std::vector<std::string> lines;
  for (std::string l; std::getline(is, l);)
    if (!l.empty()) lines.push_back(l.size() > 300 ? l.substr(0, 300) + "..." : l);
  std::string out;
  for (std::size_t i = lines.size() > std::size_t(n) ? lines.size() - std::size_t(n) : 0;
       i < lines.size(); ++i)
    out += (out.empty() ? "" : "\n") + lines[i];
  return out;
}

} // namespace cacc::tune
