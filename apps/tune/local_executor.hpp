#pragma once
// cacc-tune's local backend (`--backend local`, the default): every step of a job is a child
// process of the tuner (tune/process.hpp). Builds have a lane of their own, one at a time, so
// that the next candidate compiles while up to --jobs trials train; a built job waits for a
// training slot, measures its latency in it (so that no training runs beside the measurement
// beyond the other slots) and trains there. --trial-timeout kills a training that runs too long.
#include "cacc/tune/executor.hpp"
#include "process.hpp"

#include <signal.h>
#include <sys/resource.h>
#include <sys/wait.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <list>
#include <thread>

namespace cacc::tune {

class LocalExecutor : public Executor {
public:
  explicit LocalExecutor(int jobs) : jobs_(std::max(1, jobs)) {}
  ~LocalExecutor() override { interrupt(); }

  int slots() const override { return jobs_; }
  int idle() const override { return 0; }
  /// A build when none is queued or running; a built job when a slot is free for it.
  bool can_start(bool builds) const override {
    const auto lane = std::count_if(active_.begin(), active_.end(), [](const Running& r) {
      return r.phase == queued || r.phase == compiling || r.phase == linking;
    });
    return builds ? lane == 0 : int(active_.size() - std::size_t(lane)) < jobs_;
  }

  void start(Job job) override {
    const Phase p = job.build ? queued : waiting;
    active_.push_back({std::move(job), p});
  }

  std::vector<Event> poll() override {
    std::vector<Event> out;
    advance();
    enforce_timeouts();
    bool reaped = false;
    int status = 0;
    struct rusage use {};
    for (pid_t pid; (pid = wait4(-1, &status, WNOHANG, &use)) > 0;) {
      reaped = true;
      for (auto it = active_.begin(); it != active_.end(); ++it)
        if (it->pid == pid) {
          it->peak_rss_mb = double(use.ru_maxrss) / 1024.0; // KiB -> MiB
          if (step_done(*it, status, out)) active_.erase(it);
          break;
        }
    }
    advance();
    if (!reaped) std::this_thread::sleep_for(std::chrono::milliseconds(50));
    return out;
  }

  void interrupt() override {
    for (auto& r : active_)
      if (r.pid > 0) kill(r.pid, SIGTERM);
    while (wait(nullptr) > 0) {
    }
    active_.clear();
  }

  std::vector<std::string> report(double) const override { return {}; }

private:
  enum Phase { queued, compiling, linking, waiting, measuring, training };
  struct Running {
    Job job;
    Phase phase;
    pid_t pid = -1;
    double step_started = 0, build_started = 0;
    double peak_rss_mb = -1; ///< of the step that ended last
    long oom_before = -1;    ///< the kernel's OOM kills when the training began
    bool timed_out = false;
  };

  static double now_s() {
    return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch())
        .count();
  }

  void run(Running& r, Phase p, const Command& c, std::vector<std::string> more = {}) {
    std::vector<std::string> argv = c.argv;
    argv.insert(argv.end(), more.begin(), more.end());
    r.phase = p, r.step_started = now_s();
    r.pid = spawn(argv, c.log);
  }

  /// Starts what can start: the first queued build when no build runs, then waiting jobs while
  /// training slots are free.
  void advance() {
    const auto in = [&](std::initializer_list<Phase> ps) {
      return int(std::count_if(active_.begin(), active_.end(), [&](const Running& r) {
        return std::find(ps.begin(), ps.end(), r.phase) != ps.end();
      }));
    };
    if (in({compiling, linking}) == 0)
      for (auto& r : active_)
        if (r.phase == queued) {
          r.build_started = now_s();
          run(r, compiling, r.job.build->compile);
          break;
        }
    for (auto& r : active_) {
      if (r.phase != waiting) continue;
      if (in({measuring, training}) >= jobs_) break;
      if (r.job.latency) {
        std::filesystem::remove(r.job.latency->log);
        run(r, measuring, *r.job.latency);
      } else {
        train(r);
      }
    }
  }

  void train(Running& r) {
    const int threads = r.job.threads > 0
                            ? r.job.threads
                            : std::max(1, int(std::thread::hardware_concurrency()) / jobs_);
    r.oom_before = oom_kills();
    std::vector<std::string> more{"--threads", std::to_string(threads)};
    for (auto& f : memory_share_flags(jobs_)) more.push_back(std::move(f));
    run(r, training, r.job.train, std::move(more));
  }

  void enforce_timeouts() {
    for (auto& r : active_)
      if (r.phase == training && r.job.timeout_s > 0 && !r.timed_out &&
          now_s() - r.step_started > r.job.timeout_s)
        r.timed_out = true, kill(r.pid, SIGKILL);
  }

  /// A step's process ended: the events it makes; true when the job is over.
  bool step_done(Running& r, int status, std::vector<Event>& out) {
    namespace fs = std::filesystem;
    const int id = r.job.trial;
    r.pid = -1;
    switch (r.phase) {
    case compiling:
      if (status == 0) {
        run(r, linking, r.job.build->link);
        return false;
      }
      [[fallthrough]];
    case linking: {
      const Build& b = *r.job.build;
      if (status == 0) {
        fs::rename(b.tmp, b.binary);
        fs::remove(b.object);
      }
      out.push_back({Event::built, id, status, now_s() - r.build_started});
      if (status != 0) return true;
      r.phase = waiting;
      return false;
    }
    case measuring: {
      const std::string& log = r.job.latency->log;
      const double us = status == 0 ? parse_latency(read_text(log)) : -1;
      Event e{Event::measured, id, status, now_s() - r.step_started, us};
      if (us < 0) e.error = failure_text(status, log, "a 'latency_us median=' line");
      out.push_back(e);
      if (us < 0) return true;
      if (r.job.budget_us > 0 && us > r.job.budget_us) {
        out.push_back({Event::rejected, id});
        return true;
      }
      train(r);
      return false;
    }
    case training: {
      Event e{Event::trained, id, status, now_s() - r.step_started};
      e.timed_out = r.timed_out;
      e.peak_rss_mb = r.peak_rss_mb;
      if (status != 0 && !r.timed_out)
        e.error = describe_training_end(status, r.oom_before, r.peak_rss_mb);
      out.push_back(e);
      return true;
    }
    case queued:
    case waiting:
      break;
    }
    return true;
  }

  int jobs_;
  std::list<Running> active_;
};

} // namespace cacc::tune
