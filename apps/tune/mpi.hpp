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
#include "process.hpp"

#include <mpi.h>
#include <nlohmann/json.hpp>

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
    double seconds = 0;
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
    double beat = t0;
    while (true) {
      int status = 0;
      const pid_t r = waitpid(pid, &status, WNOHANG);
      if (r == pid) {
        s.status = status;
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
        if (ld.status == 0)
          std::filesystem::rename(c.at("tmp").get<std::string>(),
                                  c.at("binary").get<std::string>());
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
            describe_status(s.status) + ": " + tail_of(l.at("log").get<std::string>());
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
    const Step t = step(argv, j["train"].at("log"), id, j.value("timeout_s", 0.0));
    r["train"] = {{"status", t.status}, {"seconds", t.seconds}, {"timed_out", t.timed_out}};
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

} // namespace cacc::tune::mpi
