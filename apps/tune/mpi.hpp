#pragma once
// cacc-tune over MPI (`--backend mpi`): rank 0 runs the search and hands each trial to a free
// worker rank as one JSON job; the worker compiles the candidate if the job says so, measures its
// latency if asked, trains it, and sends back what happened. Messages are JSON text.
//
//   rank 0 -> worker: job {trial_id, compile?, latency?, budget_us, train, threads, timeout_s},
//                     ping (every heartbeat, so a worker notices a lost rank 0), stop
//   worker -> rank 0: heartbeat {trial_id} while a job runs, result {trial_id, compile?,
//                     latency_us?, rejected?, train?}
// A worker that is silent for --worker-timeout seconds is lost: its trial fails or is retried.
// docs/tuning.md, "Over MPI", has the protocol and the failure rules.
#include "cacc/tune/executor.hpp"
#include "process.hpp"

#include <mpi.h>
#include <nlohmann/json.hpp>
#include <sys/resource.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <optional>
#include <thread>

namespace cacc::tune::mpi {

using nlohmann::json;

enum Tag : int { job = 1, result = 2, heartbeat = 3, stop = 4, ping = 5 };

inline double now_s() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

inline void send(int to, Tag tag, const json& j) {
  const std::string s = j.dump();
  MPI_Send(s.data(), int(s.size()), MPI_CHAR, to, tag, MPI_COMM_WORLD);
}

struct Message {
  int from = -1;
  Tag tag{};
  json body;
};

/// The next message from `from` (any rank by default), if one has arrived.
inline std::optional<Message> poll(int from = MPI_ANY_SOURCE) {
  int flag = 0;
  MPI_Status st;
  MPI_Iprobe(from, MPI_ANY_TAG, MPI_COMM_WORLD, &flag, &st);
  if (!flag) return std::nullopt;
  int n = 0;
  MPI_Get_count(&st, MPI_CHAR, &n);
  std::string s(std::size_t(n), '\0');
  MPI_Recv(s.data(), n, MPI_CHAR, st.MPI_SOURCE, st.MPI_TAG, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
  Message m{st.MPI_SOURCE, Tag(st.MPI_TAG), {}};
  m.body = s.empty() ? json() : json::parse(s);
  return m;
}

/// A worker rank: runs jobs until rank 0 says stop (0) or is lost (1).
class Worker {
public:
  /// local_workers: the workers on this node, sharing its cores (a job's default --threads).
  Worker(int rank, double worker_timeout_s, int local_workers)
      : rank_(rank), local_workers_(local_workers), heartbeat_s_(worker_timeout_s / 6),
        leader_timeout_s_(worker_timeout_s) {}

  int run() {
    last_heard_ = now_s();
    while (true) {
      if (auto m = poll(0)) {
        last_heard_ = now_s();
        if (m->tag == stop) return stopped(m->body);
        if (m->tag == job) run_job(m->body);
        if (stopped_) return stopped(stop_);
      } else if (now_s() - last_heard_ > leader_timeout_s_) {
        lost_leader();
      } else {
        std::this_thread::sleep_for(std::chrono::milliseconds(20));
      }
      if (leader_lost_) lost_leader();
    }
  }

private:
  struct Step {
    int status = -1;
    double seconds = 0, peak_rss_mb = -1;
    long oom_before = -1;
    bool timed_out = false, ran = false;
  };

  /// Rank 0's stop says whether every rank is still there to finalise MPI with.
  static int stopped(const json& body) {
    if (body.is_object() && !body.value("finalize", true)) {
      std::fflush(stdout);
      _exit(0); // MPI_Finalize would wait for a lost rank forever
    }
    return 0;
  }

  [[noreturn]] void lost_leader() const {
    std::fprintf(stderr, "cacc-tune: worker %d: rank 0 is silent for %.0f s; stopping\n", rank_,
                 leader_timeout_s_);
    std::fflush(stdout);
    std::fflush(stderr);
    _exit(1); // MPI_Finalize would wait for the lost rank 0 (it did, now and then, for ever)
  }

  /// Runs one child process, sending heartbeats and watching rank 0 meanwhile.
  Step step(const std::vector<std::string>& argv, const std::string& log, int trial,
            double timeout_s = 0) {
    Step s;
    const double t0 = now_s();
    pid_t pid;
    try {
      std::filesystem::remove(log);
      pid = spawn(argv, log);
    } catch (const std::exception& e) {
      std::ofstream(log, std::ios::app) << e.what() << "\n";
      s.status = 127 << 8;
      return s;
    }
    s.ran = true;
    s.oom_before = oom_kills();
    double beat = t0;
    while (true) {
      int status = 0;
      struct rusage use {};
      const pid_t r = wait4(pid, &status, WNOHANG, &use);
      if (r == pid) {
        s.status = status, s.peak_rss_mb = double(use.ru_maxrss) / 1024.0; // KiB -> MiB
        break;
      }
      const double t = now_s();
      if (t - beat >= heartbeat_s_) send(0, heartbeat, {{"trial_id", trial}}), beat = t;
      while (auto m = poll(0)) {
        last_heard_ = t;
        if (m->tag == stop) stopped_ = true, stop_ = m->body;
      }
      if (t - last_heard_ > leader_timeout_s_) leader_lost_ = true;
      if (stopped_ || leader_lost_ || (timeout_s > 0 && t - t0 > timeout_s)) {
        s.timed_out = !stopped_ && !leader_lost_;
        kill(pid, SIGKILL);
        s.status = wait_for(pid);
        break;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    s.seconds = now_s() - t0;
    return s;
  }

  static std::vector<std::string> strings(const json& j) {
    return j.get<std::vector<std::string>>();
  }

  void run_job(const json& j) {
    const int id = j.at("trial_id");
    json r = {{"trial_id", id}};
    if (j.contains("compile")) {
      const json& c = j["compile"];
      Step cc = step(strings(c.at("cc")), c.at("log"), id);
      if (cc.ran && cc.status == 0 && !stopped_ && !leader_lost_) {
        const std::string log = c.at("log").get<std::string>() + ".link";
        Step ld = step(strings(c.at("ld")), log, id);
        { // the link's output after the compile's, in one log
          std::ofstream(c.at("log").get<std::string>(), std::ios::app) << read_text(log);
          std::filesystem::remove(log);
        }
        if (ld.status == 0) {
          std::filesystem::rename(c.at("tmp").get<std::string>(),
                                  c.at("binary").get<std::string>());
          if (c.contains("object")) std::filesystem::remove(c["object"].get<std::string>());
        }
        cc.status = ld.status, cc.seconds += ld.seconds;
      }
      r["compile"] = {{"status", cc.status}, {"seconds", cc.seconds}};
      if (cc.status != 0 || stopped_ || leader_lost_) return reply(r);
    }
    if (j.contains("latency")) {
      const json& l = j["latency"];
      const Step s = step(strings(l.at("argv")), l.at("log"), id);
      const double us =
          s.status == 0 ? parse_latency(read_text(l.at("log").get<std::string>())) : -1;
      r["latency_seconds"] = s.seconds;
      if (us < 0) {
        r["latency_error"] =
            failure_text(s.status, l.at("log").get<std::string>(), "a 'latency_us median=' line");
        return reply(r);
      }
      r["latency_us"] = us;
      if (j.value("budget_us", 0.0) > 0 && us > j["budget_us"].get<double>()) {
        r["rejected"] = true;
        return reply(r);
      }
    }
    if (stopped_ || leader_lost_) return;
    auto argv = strings(j.at("train").at("argv"));
    int threads = j.value("threads", 0);
    if (threads <= 0)
      threads = std::max(1, int(std::thread::hardware_concurrency()) / local_workers_);
    argv.insert(argv.end(), {"--threads", std::to_string(threads)});
    for (auto& f : memory_share_flags(local_workers_)) argv.push_back(std::move(f));
    const Step t = step(argv, j["train"].at("log"), id, j.value("timeout_s", 0.0));
    r["train"] = {{"status", t.status},
                  {"seconds", t.seconds},
                  {"timed_out", t.timed_out},
                  {"peak_rss_mb", t.peak_rss_mb}};
    if (t.status != 0 && !t.timed_out)
      r["train"]["error"] = describe_training_end(t.status, t.oom_before, t.peak_rss_mb);
    reply(r);
  }

  void reply(const json& r) {
    if (!leader_lost_ && !stopped_) send(0, result, r);
  }

  int rank_, local_workers_;
  double heartbeat_s_, leader_timeout_s_, last_heard_ = 0;
  bool stopped_ = false, leader_lost_ = false;
  json stop_;
};

/// Rank 0's side: the search's executor over the worker ranks 1..n. A job goes whole to a free
/// worker, which reports once at its end; a worker silent for --worker-timeout is lost, with its
/// job, and never given another.
class Leader : public Executor {
public:
  Leader(int workers, double worker_timeout_s) : timeout_s_(worker_timeout_s) {
    for (int r = 1; r <= workers; ++r) workers_.push_back(Rank{r});
    started_ = now_s();
  }
  ~Leader() override { interrupt(); }

  int slots() const override {
    return int(
        std::count_if(workers_.begin(), workers_.end(), [](const Rank& w) { return w.alive; }));
  }
  int idle() const override {
    return int(std::count_if(workers_.begin(), workers_.end(),
                             [](const Rank& w) { return w.alive && w.trial < 0; }));
  }
  bool can_start(bool) const override { return idle() > 0; }

  void start(Job j) override {
    Rank& w = *std::find_if(workers_.begin(), workers_.end(),
                            [](const Rank& x) { return x.alive && x.trial < 0; });
    json job = {{"trial_id", j.trial},
                {"budget_us", j.budget_us},
                {"threads", j.threads},
                {"timeout_s", j.timeout_s}};
    job["train"] = {{"argv", j.train.argv}, {"log", j.train.log}};
    if (j.build)
      job["compile"] = {{"cc", j.build->compile.argv}, {"ld", j.build->link.argv},
                        {"log", j.build->compile.log}, {"tmp", j.build->tmp},
                        {"binary", j.build->binary},   {"object", j.build->object}};
    if (j.latency) job["latency"] = {{"argv", j.latency->argv}, {"log", j.latency->log}};
    w.trial = j.trial, w.last_heard = now_s();
    send(w.rank, tune::mpi::job, job);
    std::printf("[trial %d] on rank %d\n", j.trial, w.rank);
  }

  std::vector<Event> poll() override {
    std::vector<Event> out;
    bool heard = false;
    const double now = now_s();
    while (auto m = mpi::poll()) {
      heard = true;
      Rank& w = workers_.at(std::size_t(m->from - 1));
      if (!w.alive) continue; // given up for lost: its trial is someone else's now
      w.last_heard = now;
      if (m->tag == result) on_result(w, m->body, out);
    }
    for (auto& w : workers_)
      if (w.alive && w.trial >= 0 && now - w.last_heard > timeout_s_) lose(w, out);
    if (now - last_ping_ > timeout_s_ / 6) {
      for (const auto& w : workers_)
        if (w.alive) send(w.rank, ping, json());
      last_ping_ = now;
    }
    if (slots() == 0)
      throw Error("every worker rank is lost; `--resume` continues the search from its "
                  "trials.jsonl");
    if (!heard) std::this_thread::sleep_for(std::chrono::milliseconds(50));
    return out;
  }

  /// Stops every worker still there (they finalise MPI only if no rank was lost).
  void interrupt() override {
    for (auto& w : workers_)
      if (w.alive) send(w.rank, stop, {{"finalize", lost_.empty()}}), w.alive = false;
  }

  /// Where each worker's time went.
  std::vector<std::string> report(double wall) const override {
    std::vector<std::string> out;
    double sc = 0, sl = 0, st = 0, sw = 0;
    char b[256];
    for (const auto& w : workers_) {
      const double life = w.lost_at > 0 ? w.lost_at - started_ : wall;
      const double wait = std::max(0.0, life - w.compile_s - w.latency_s - w.train_s);
      std::snprintf(b, sizeof b,
                    "worker rank=%d trials=%d compile_s=%.1f latency_s=%.1f train_s=%.1f "
                    "wait_s=%.1f lost=%d",
                    w.rank, w.trials, w.compile_s, w.latency_s, w.train_s, wait,
                    w.lost_at > 0 ? 1 : 0);
      out.emplace_back(b);
      sc += w.compile_s, sl += w.latency_s, st += w.train_s, sw += wait;
    }
    const double all = std::max(1e-9, sc + sl + st + sw);
    std::snprintf(b, sizeof b, "workers=%zu compile=%.1f%% latency=%.1f%% train=%.1f%% wait=%.1f%%",
                  workers_.size(), 100 * sc / all, 100 * sl / all, 100 * st / all, 100 * sw / all);
    if (!workers_.empty()) out.emplace_back(b);
    return out;
  }

  /// Ranks given up for lost: MPI_Finalize would wait for them forever.
  bool lost_any() const { return !lost_.empty(); }

private:
  struct Rank {
    int rank = 0;
    bool alive = true;
    int trial = -1; ///< running, or -1: free
    double last_heard = 0, compile_s = 0, latency_s = 0, train_s = 0, lost_at = 0;
    int trials = 0;
  };

  /// A worker's result as the steps it reports.
  void on_result(Rank& w, const json& r, std::vector<Event>& out) {
    const int id = r.at("trial_id").get<int>();
    w.trial = -1, ++w.trials;
    if (r.contains("compile")) {
      const int st = r["compile"].at("status");
      const double sec = r["compile"].at("seconds");
      w.compile_s += sec;
      out.push_back({Event::built, id, st, sec});
      if (st != 0) return;
    }
    const double lat_s = r.value("latency_seconds", 0.0);
    w.latency_s += lat_s;
    if (r.contains("latency_error")) {
      Event e{Event::measured, id, 1, lat_s};
      e.error = r["latency_error"].get<std::string>();
      return out.push_back(e);
    }
    if (r.contains("latency_us"))
      out.push_back({Event::measured, id, 0, lat_s, r["latency_us"].get<double>()});
    if (r.value("rejected", false)) return out.push_back({Event::rejected, id});
    const json& tr = r.at("train");
    Event e{Event::trained, id, tr.at("status").get<int>(), tr.at("seconds").get<double>()};
    e.timed_out = tr.value("timed_out", false);
    e.peak_rss_mb = tr.value("peak_rss_mb", -1.0);
    e.error = tr.value("error", "");
    w.train_s += e.seconds;
    out.push_back(e);
  }

  void lose(Rank& w, std::vector<Event>& out) {
    w.alive = false, w.lost_at = now_s();
    lost_.push_back(w.rank);
    std::printf("[rank %d] lost\n", w.rank);
    Event e{Event::lost, w.trial};
    e.error = "worker rank " + std::to_string(w.rank) + " lost (silent for " +
              std::to_string(int(timeout_s_)) + " s, --worker-timeout)";
    out.push_back(e);
    w.trial = -1;
  }

  std::vector<Rank> workers_;
  std::vector<int> lost_;
  double timeout_s_, started_ = 0, last_ping_ = 0;
};

} // namespace cacc::tune::mpi
