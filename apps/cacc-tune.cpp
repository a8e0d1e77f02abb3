// cacc-tune: the thesis's automated optimisation (KerasTuner's random search, Bayesian
// optimisation and Hyperband) where a candidate's shape is a newly compiled network: each shape
// is written as a header, compiled into a trial trainer (cacc-trial) with the project's own flags
// and cached by hash; run-time hyper-parameters are flags of the trial; trials are processes.
//   cacc-tune --dataset DIR --optimiser random|bayesian|hyperband --max-trials N --max-epochs E
// docs/tuning.md describes the work directory, trials.jsonl and the report.
#include "cacc/codegen/candidate_header.hpp"
#include "cacc/core/fingerprint.hpp"
#include "cacc/data/thesis_dataset.hpp"
#include "cacc/io/atomic.hpp"
#include "cacc/io/hdf5.hpp"
#include "cacc/io/tensorboard.hpp"
#include "cacc/tune/candidate.hpp"
#include "cacc/tune/gp.hpp"
#include "cacc/tune/hyperband.hpp"
#include "cacc/tune/proposer.hpp"
#include "cacc/tune/space.hpp"
#include "cacc/tune/toolchain.hpp"
#include "cacc/tune/trial.hpp"
#include "common/flags.hpp"
#include "common/tune_report.hpp"
#include "tune/check_flags.hpp"
#include "tune/process.hpp"
#ifdef CACC_WITH_MPI
#include "tune/mpi.hpp"
#endif

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <optional>
#include <set>
#include <sstream>
#include <thread>

using namespace cacc;
using nlohmann::json;
namespace fs = std::filesystem;

namespace {

volatile std::sig_atomic_t interrupted = 0;
extern "C" void on_signal(int) { interrupted = 1; }

double now_s() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

std::string read_file(const fs::path& p) { return tune::read_text(p); }

using tune::describe_status;
using tune::spawn;
using tune::tail_of;
using tune::TrialState;

// ---------------------------------------------------------------------------------------------
struct Options {
  std::string dataset, space_path, optimiser = "random", inner, train = "all",
                                   objective = "val_accuracy";
  std::string work_dir = "tune-work", cache_dir, model, acquisition = "ei", trial_args,
              split = "Test";
  int max_trials = 10, max_epochs = 10, factor = 3, jobs = 1, threads = 0, initial_points = 3,
      kfold = 5;
  std::uint64_t seed = 1;
  double latency_budget_us = 0;
  bool resume = false, dry_run = false;
  std::string backend = "local";
  double trial_timeout = 0, worker_timeout = 60; ///< seconds (0: no trial timeout)
  int retries = 0; ///< runs again of a trial that timed out or lost its worker
};

/// What identifies a search: a work directory holds one.
json search_identity(const Options& o, const std::string& space_text) {
  return {{"dataset", fs::absolute(o.dataset).lexically_normal().string()},
          {"space", json::parse(space_text)},
          {"optimiser", o.optimiser},
          {"inner_optimiser", o.inner},
          {"train", o.train},
          {"objective", o.objective},
          {"kfold", o.objective == "kfold" ? o.kfold : 0},
          {"max_epochs", o.max_epochs},
          {"factor", o.optimiser == "hyperband" ? o.factor : 0},
          {"initial_points", o.optimiser == "bayesian" ? o.initial_points : 0},
          {"acquisition", o.optimiser == "bayesian" ? o.acquisition : ""},
          {"latency_budget_us", o.latency_budget_us},
          {"trial_args", o.trial_args},
          {"seed", o.seed}};
}

struct Candidate {
  std::string hash, header, type, binary; ///< binary: the trial trainer
  std::vector<std::string> extra;         ///< arguments before the trainer's own (--net thesis)
  enum State { absent, compiling, ready, failed } state = absent;
  double compile_seconds = 0;
  std::optional<double> latency_us;
  std::string error;
  bool cached = false;
  int builder = -1; ///< MPI: the rank compiling it
};

/// A trial as the search runs it: its record, and where and since when it runs.
struct Trial : tune::TrialRecord {
  double started = 0;
  pid_t pid = -1;
  int attempts = 0, worker = -1; ///< worker: the MPI rank running it
  bool timed_out = false;
};

std::string config_str(const tune::Config& c) {
  std::string s;
  for (const auto& [k, v] : c.items()) s += (s.empty() ? "" : " ") + k + "=" + tune::flag_text(v);
  return s;
}

// ---------------------------------------------------------------------------------------------
class Tuner {
public:
  Tuner(Options o, tune::Space space, std::string space_text, tune::Toolchain tc, fs::path bin_dir,
        int classes)
      : o_(std::move(o)), space_(std::move(space)), space_text_(std::move(space_text)),
        tc_(std::move(tc)), bin_dir_(std::move(bin_dir)), classes_(classes) {
    // absolute: the compiler looks for the candidate header from the trial source's directory
    work_ = fs::absolute(o_.work_dir).lexically_normal();
    cache_ = o_.cache_dir.empty() ? work_ / "cache" : fs::absolute(o_.cache_dir).lexically_normal();
    log_ = tune::TrialLog(work_ / "trials.jsonl");
    using B = tune::BayesianProposer;
    if (o_.optimiser == "hyperband")
      proposer_ =
          std::make_unique<tune::HyperbandProposer>(space_, o_.max_epochs, o_.factor, o_.seed);
    else if (o_.train == "none")
      proposer_ = std::make_unique<tune::FixedProposer>(space_, o_.max_epochs);
    else if (o_.optimiser == "bayesian")
      proposer_ =
          std::make_unique<B>(space_, o_.max_trials, o_.max_epochs, o_.initial_points,
                              o_.acquisition == "ucb" ? B::Acquisition::upper_confidence_bound
                                                      : B::Acquisition::expected_improvement,
                              o_.seed);
    else
      proposer_ =
          std::make_unique<tune::RandomProposer>(space_, o_.max_trials, o_.max_epochs, o_.seed);
  }

  int run() {
    prepare_work_dir();
    log_experiment();
    started_ = now_s() - earlier_wall_; // a resumed search's clock goes on from its last record
    std::printf("cacc-tune: %s search over %zu configurations (%s), %s; work dir %s\n",
                o_.optimiser.c_str(), space_.size(), o_.train.c_str(), o_.objective.c_str(),
                work_.c_str());
    while (true) {
      if (interrupted) return stop_children();
      propose();
      if (mpi()) {
        start_trials_mpi();
      } else {
        start_compile();
        start_trials();
      }
      if (!compiling_ && running() == 0 && !pending_work()) {
        propose(); // a rejected or recorded trial may have freed a place
        if (!pending_work()) break;
        continue;
      }
      if (mpi()) {
        poll_workers();
      } else {
        enforce_timeouts();
        reap();
      }
      if (!reaped_) std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
    return finish();
  }

  ~Tuner() { stop_workers(); }

private:
  // -- the work directory ---------------------------------------------------------------------
  void prepare_work_dir() {
    const json id = search_identity(o_, space_text_);
    const fs::path sj = work_ / "search.json";
    if (fs::exists(sj)) {
      if (!o_.resume)
        throw Error(work_.string() + " holds a search already: --resume continues it, or choose "
                                     "another --work-dir");
      json old;
      try {
        old = json::parse(read_file(sj));
      } catch (const json::exception&) {
        throw Error(sj.string() + ": corrupt (not JSON)");
      }
      for (const auto& [k, v] : id.items())
        if (!old.contains(k) || old[k] != v)
          throw Error(work_.string() + " holds a different search (" + k + ": " +
                      (old.contains(k) ? old[k].dump() : "absent") + " there, " + v.dump() +
                      " here)");
      load_log();
    } else {
      if (fs::exists(work_) && !fs::is_empty(work_) && !o_.resume)
        throw Error(work_.string() + " exists and is not a cacc-tune work dir");
      // Without search.json nothing says which search the trials belong to: rerunning them
      // under their old ids would overwrite trials/0..N.
      if (fs::exists(work_ / "trials.jsonl") || fs::exists(work_ / "trials"))
        throw Error(sj.string() + " is missing: " + work_.string() +
                    " holds trials of an unknown search (restore search.json, or choose another "
                    "--work-dir)");
      fs::create_directories(work_);
      io::write_text_atomically(sj.string(), [&](std::ostream& os) { os << id.dump(1) << "\n"; });
    }
    fs::create_directories(work_ / "trials");
    fs::create_directories(work_ / "candidates");
    fs::create_directories(cache_);
  }

  void load_log() {
    const auto r = log_.load();
    if (r.cut_off_line)
      std::fprintf(stderr, "cacc-tune: trials.jsonl line %d is cut off (ignored)\n",
                   r.cut_off_line);
    // What the earlier runs spent, so that a resumed search reports the whole search's time.
    train_total_ += r.train_seconds, compile_total_ += r.compile_seconds;
    earlier_wall_ = std::max(earlier_wall_, r.elapsed_seconds);
    next_id_ = std::max(next_id_, r.next_id);
    done_ = r.finished;
    std::printf("resuming: %zu finished trials on record\n", done_.size());
  }

  void log_state(const Trial& t, const Candidate* c) {
    tune::LineContext x;
    x.elapsed_seconds = now_s() - started_, x.time = std::time(nullptr);
    if (c)
      x.compile_seconds = c->compile_seconds, x.compile_cached = c->cached,
      x.latency_us = c->latency_us;
    log_.append(tune::log_line(t, x));
  }

  // -- candidates -----------------------------------------------------------------------------
  bool fixed_net() const { return o_.train == "one" || o_.train == "none"; }

  Candidate& candidate_for(const tune::Config& c) {
    if (fixed_net()) {
      auto& k = cands_["thesis-fixed"];
      if (k.hash.empty()) {
        k.hash = "thesis-fixed", k.type = "cacc::models::ThesisNet";
        k.binary = (bin_dir_ / "cacc-train").string(), k.extra = {"--net", "thesis"};
        k.state = Candidate::ready;
      }
      return k;
    }
    const tune::Config shape = space_.shape_of(c);
    const auto net = tune::CandidateShape::of(shape, classes_);
    const std::string type = net.type(),
                      header = codegen::candidate_header(net, config_str(shape), shape.dump());
    Fnv1a f;
    f.add(header), f.add(tc_.fingerprint);
    const std::string h = f.hex();
    auto& k = cands_[h];
    if (k.hash.empty()) {
      k.hash = h, k.header = header, k.type = type;
      k.binary = (cache_ / h / "cacc-trial").string();
      if (fs::exists(k.binary)) k.state = Candidate::ready, k.cached = true;
      if (const auto lat = cache_ / h / "latency_us"; k.cached && fs::exists(lat))
        k.latency_us = std::stod(read_file(lat));
    }
    return k;
  }

  struct CompileJob {
    std::vector<std::string> cc, ld;
    fs::path log, tmp, binary, object;
  };
  /// Writes the candidate's header and gives its compile and link commands.
  CompileJob compile_job(const Candidate& c) {
    const fs::path dir = cache_ / c.hash;
    fs::create_directories(dir);
    const fs::path hdr = work_ / "candidates" / (c.hash + ".hpp");
    io::write_text_atomically(hdr.string(), [&](std::ostream& os) { os << c.header; });
    io::write_text_atomically((dir / "candidate.hpp").string(),
                              [&](std::ostream& os) { os << c.header; });
    fs::remove(dir / "compile.log");
    CompileJob j{
        {}, {}, dir / "compile.log", dir / "cacc-trial.tmp", dir / "cacc-trial", dir / "trial.o"};
    if (!tc_.launcher.empty()) j.cc.push_back(tc_.launcher);
    j.cc.push_back(tc_.compiler);
    for (const auto& a : tc_.compile) j.cc.push_back(a);
    j.cc.push_back("-DCACC_CANDIDATE_HEADER=\"" + (dir / "candidate.hpp").string() + "\"");
    j.cc.insert(j.cc.end(), {"-c", tc_.source, "-o", j.object.string()});
    j.ld = {tc_.compiler, j.object.string()};
    for (const auto& a : tc_.link) j.ld.push_back(a);
    j.ld.insert(j.ld.end(), {"-o", j.tmp.string()});
    std::printf("[compile] %s: %s\n", c.hash.c_str(), c.type.c_str());
    std::fflush(stdout);
    return j;
  }

  void start_compile() {
    if (compiling_) return;
    for (auto& t : trials_) {
      if (t.state != TrialState::pending) continue;
      Candidate& c = cands_.at(t.hash);
      if (c.state != Candidate::absent) continue;
      CompileJob j = compile_job(c);
      compile_ = {c.hash, std::move(j.ld), now_s()};
      compile_pid_ = spawn(j.cc, j.log);
      compiling_ = true, linking_ = false;
      c.state = Candidate::compiling;
      return;
    }
  }

  void compile_failed(Candidate& c, int status, double seconds) {
    const fs::path log = cache_ / c.hash / "compile.log";
    c.state = Candidate::failed;
    c.compile_seconds = seconds;
    c.error = "compile of " + c.type + " failed (" + describe_status(status) +
              "): " + tail_of(log, 8) + " [" + log.string() + "]";
    std::printf("[compile] %s FAILED: see %s\n", c.hash.c_str(), log.c_str());
  }
  void compiled(Candidate& c, double seconds) {
    fs::remove(cache_ / c.hash / "trial.o");
    c.compile_seconds = seconds;
    compile_total_ += c.compile_seconds;
    ++compiled_;
    c.state = Candidate::ready;
    std::printf("[compile] %s ready in %.1f s\n", c.hash.c_str(), c.compile_seconds);
  }

  void compile_step_done(int status) {
    Candidate& c = cands_.at(compile_.hash);
    const fs::path dir = cache_ / c.hash;
    if (status != 0) {
      compiling_ = false;
      return compile_failed(c, status, now_s() - compile_.started);
    }
    if (!linking_) {
      linking_ = true;
      compile_pid_ = spawn(compile_.link, dir / "compile.log");
      return;
    }
    compiling_ = false;
    fs::rename(dir / "cacc-trial.tmp", dir / "cacc-trial");
    compiled(c, now_s() - compile_.started);
  }

  std::vector<std::string> latency_argv(const Candidate& c) const {
    std::vector<std::string> argv = {c.binary};
    argv.insert(argv.end(), c.extra.begin(), c.extra.end());
    argv.push_back("--measure-latency");
    return argv;
  }
  fs::path latency_log(const Candidate& c) const {
    return work_ / "candidates" / (c.hash + ".latency.log");
  }
  void set_latency(Candidate& c, double us) {
    c.latency_us = us;
    if (c.hash != "thesis-fixed")
      io::write_text_atomically((cache_ / c.hash / "latency_us").string(),
                                [&](std::ostream& os) { os << us << "\n"; });
  }

  /// Batch-1 inference latency of a ready candidate, measured once (and cached with it).
  double latency_of(Candidate& c) {
    if (c.latency_us) return *c.latency_us;
    const fs::path log = latency_log(c);
    const int status = tune::run_and_wait(latency_argv(c), log);
    const double us = status == 0 ? tune::parse_latency(read_file(log)) : -1;
    if (us < 0) throw Error("latency measurement of " + c.type + " failed: " + tail_of(log));
    set_latency(c, us);
    return us;
  }

  bool over_latency_budget(const Candidate& c) const {
    return o_.latency_budget_us > 0 && c.latency_us && *c.latency_us > o_.latency_budget_us;
  }
  void reject(Trial& t, const Candidate& c) {
    t.state = TrialState::rejected;
    t.error = "latency " + std::to_string(*c.latency_us) + " us over the budget of " +
              std::to_string(o_.latency_budget_us) + " us";
    log_state(t, &c);
    std::printf("[trial %d] %s: rejected (%s)\n", t.id, config_str(t.config).c_str(),
                t.error.c_str());
  }

  // -- trials ---------------------------------------------------------------------------------
  int running() const {
    int n = 0;
    for (const auto& t : trials_) n += t.state == TrialState::running;
    return n;
  }
  bool pending_work() const {
    for (const auto& t : trials_)
      if (t.state == TrialState::pending) return true;
    return false;
  }

  /// Adds a trial; one finished before (same config, epochs, bracket, round) is taken as it was.
  Trial& add_trial(tune::Config c, int epochs, int bracket = -1, int round = -1, int parent = -1) {
    Trial t;
    t.config = std::move(c), t.epochs = epochs, t.bracket = bracket, t.round = round,
    t.parent = parent;
    t.hash = candidate_for(t.config).hash;
    if (auto it = done_.find(t.key()); it != done_.end()) {
      static_cast<tune::TrialRecord&>(t) = it->second;
      t.hash = candidate_for(t.config).hash;
      std::printf("[trial %d] %s: %s on record (objective %.4f)\n", t.id,
                  config_str(t.config).c_str(), tune::name(t.state).c_str(), t.objective);
    } else {
      t.id = next_id_++;
    }
    trials_.push_back(std::move(t));
    return trials_.back();
  }

  void fail(Trial& t, const Candidate* c, std::string error) {
    t.state = TrialState::failed, t.error = std::move(error);
    log_state(t, c);
    std::printf("[trial %d] failed: %s\n", t.id, t.error.c_str());
  }

  void start_trials() {
    for (auto& t : trials_) {
      if (t.state != TrialState::pending) continue;
      Candidate& c = cands_.at(t.hash);
      if (c.state == Candidate::failed) {
        fail(t, &c, c.error);
        continue;
      }
      if (c.state != Candidate::ready) continue;
      if (running() >= o_.jobs) return;
      latency_of(c);
      if (over_latency_budget(c)) {
        reject(t, c);
        continue;
      }
      launch(t, c);
    }
  }

  /// A trial's command line (without --threads) in its freshly made folder.
  std::vector<std::string> trial_argv(const Trial& t, const Candidate& c) {
    const fs::path dir = work_ / "trials" / std::to_string(t.id);
    fs::remove_all(dir);
    fs::create_directories(dir);
    std::vector<std::string> a = {c.binary};
    a.insert(a.end(), c.extra.begin(), c.extra.end());
    a.insert(a.end(), {"--dataset", o_.dataset, "--model", (dir / "model.h5").string(), "--result",
                       (dir / "result.json").string(), "--log-dir", dir.string(), "--epochs",
                       std::to_string(t.epochs), "--patience", "0", "--monitor",
                       o_.objective == "val_loss" ? "val_loss" : "val_accuracy", "--seed",
                       std::to_string(o_.seed), "--checkpoint", (dir / "checkpoint.h5").string()});
    if (t.parent >= 0) { // Hyperband: go on from the previous round's state
      const fs::path from = work_ / "trials" / std::to_string(t.parent) / "checkpoint.h5";
      fs::copy_file(from, dir / "checkpoint.h5", fs::copy_options::overwrite_existing);
      a.push_back("--resume");
    }
    if (o_.objective == "kfold") a.insert(a.end(), {"--kfold", std::to_string(o_.kfold)});
    if (o_.objective == "leave_pair_out") a.insert(a.end(), {"--cv", "leave-pair-out"});
    for (const auto& p : space_.params) {
      if (p.shape) continue;
      const auto& v = t.config.at(p.name);
      a.push_back(p.flag);
      a.push_back(tune::flag_text(v));
    }
    std::istringstream extra(o_.trial_args);
    for (std::string w; extra >> w;) a.push_back(w);
    std::ofstream cmd(dir / "command.txt");
    for (const auto& w : a) cmd << w << " ";
    cmd << "\n";
    return a;
  }

  void launch(Trial& t, Candidate& c) {
    std::vector<std::string> a = trial_argv(t, c);
    const int threads =
        o_.threads > 0
            ? o_.threads
            : std::max(1, int(std::thread::hardware_concurrency()) / std::max(1, o_.jobs));
    a.insert(a.end(), {"--threads", std::to_string(threads)});
    t.pid = spawn(a, work_ / "trials" / std::to_string(t.id) / "log.txt");
    started(t, c);
  }

  void started(Trial& t, const Candidate& c) {
    t.state = TrialState::running, t.started = now_s(), t.timed_out = false, ++t.attempts;
    log_state(t, &c);
    std::printf(
        "[trial %d] %s: %s %d epochs%s (candidate %s)%s\n", t.id, config_str(t.config).c_str(),
        c.state == Candidate::ready ? "training" : "compiling, then training", t.epochs,
        t.parent >= 0 ? (" from trial " + std::to_string(t.parent)).c_str() : "", c.hash.c_str(),
        t.worker > 0 ? (" on rank " + std::to_string(t.worker)).c_str() : "");
    std::fflush(stdout);
  }

  /// A trial that timed out or lost its worker: pending again while --retries allows.
  bool retry(Trial& t, const std::string& why) {
    if (t.attempts > o_.retries) return false;
    t.state = TrialState::retrying, t.error = why, t.pid = -1, t.worker = -1;
    log_state(t, &cands_.at(t.hash));
    std::printf("[trial %d] %s; run again (attempt %d of %d)\n", t.id, why.c_str(), t.attempts + 1,
                o_.retries + 1);
    t.state = TrialState::pending, t.error.clear();
    return true;
  }

  void trial_done(Trial& t, int status, std::optional<double> seconds = std::nullopt) {
    const fs::path dir = work_ / "trials" / std::to_string(t.id);
    t.train_seconds = seconds ? *seconds : now_s() - t.started;
    if (t.timed_out) {
      const std::string why =
          "timed out after " + std::to_string(int(o_.trial_timeout)) + " s (--trial-timeout)";
      if (retry(t, why)) return;
    }
    train_total_ += t.train_seconds;
    t.pid = -1;
    json r;
    if (status == 0) {
      try {
        r = json::parse(read_file(dir / "result.json"));
      } catch (const std::exception& e) {
        t.state = TrialState::failed, t.error = std::string("no result: ") + e.what();
      }
    } else if (t.timed_out) {
      t.state = TrialState::failed,
      t.error = "timed out after " + std::to_string(int(o_.trial_timeout)) + " s (--trial-timeout)";
    } else {
      t.state = TrialState::failed,
      t.error = describe_status(status) + ": " + tail_of(dir / "log.txt");
    }
    if (t.state != TrialState::failed) {
      t.metrics = r;
      const json* v = nullptr;
      if (o_.objective == "kfold" && r.contains("kfold")) v = &r["kfold"]["mean"];
      if (o_.objective == "leave_pair_out" && r.contains("leave_pair_out"))
        v = &r["leave_pair_out"]["pooled"];
      if (o_.objective == "val_accuracy" && r.contains("val_accuracy")) v = &r["val_accuracy"];
      if (o_.objective == "val_loss" && r.contains("val_loss")) v = &r["val_loss"];
      if (v && v->is_number()) {
        t.objective = o_.objective == "val_loss" ? -v->get<double>() : v->get<double>();
        t.state = TrialState::completed;
      } else {
        t.state = TrialState::failed, t.error = "the result has no " + o_.objective;
      }
    }
    log_state(t, &cands_.at(t.hash));
    if (t.state == TrialState::completed) log_tensorboard(t);
    log_session(t, t.state == TrialState::completed);
    if (t.state == TrialState::completed)
      std::printf("[trial %d] completed: %s %.4f in %.0f s\n", t.id, o_.objective.c_str(),
                  o_.objective == "val_loss" ? -t.objective : t.objective, t.train_seconds);
    else
      std::printf("[trial %d] failed: %s\n", t.id, t.error.c_str());
    std::fflush(stdout);
  }

  /// TensorBoard's HParams tab: the experiment (the space's parameters and values; the objective
  /// and the trial trainer's validation curves as metrics) once, at the top of the work dir.
  void log_experiment() {
    for (const auto& e : fs::directory_iterator(work_))
      if (e.path().filename().string().rfind("events.out.tfevents.", 0) == 0)
        return; // a resumed search wrote it before
    std::vector<io::tb::HParamInfo> hp;
    for (const auto& p : space_.params) {
      io::tb::HParamInfo h{p.name, {}};
      for (const auto& v : p.values) h.values.push_back(hvalue(v));
      hp.push_back(std::move(h));
    }
    io::write_hparams_experiment(work_.string(), hp,
                                 {{"hparams", "objective/" + o_.objective, true},
                                  {"validation", "epoch_accuracy", true},
                                  {"validation", "epoch_loss", true}});
  }
  static io::tb::HValue hvalue(const json& v) {
    if (v.is_boolean()) return v.get<bool>();
    if (v.is_number()) return v.get<double>();
    return v.is_string() ? v.get<std::string>() : v.dump();
  }
  /// A finished trial as an HParams session (run trials/ID).
  void log_session(const Trial& t, bool success) {
    std::vector<std::pair<std::string, io::tb::HValue>> hp;
    for (const auto& [k, v] : t.config.items()) hp.emplace_back(k, hvalue(v));
    const double end = io::tb::now();
    io::write_hparams_session((work_ / "trials" / std::to_string(t.id)).string(), hp,
                              end - t.train_seconds, end, success);
  }

  /// TensorBoard: the trial's own runs (trials/ID/train, .../validation) come from the trial
  /// trainer; here its hyper-parameters and objective (trials/ID/hparams: a string as its index
  /// among the parameter's values) and the search's progress (search: objective and best so far,
  /// step = trial id).
  void log_tensorboard(const Trial& t) {
    io::EventWriter hp((work_ / "trials" / std::to_string(t.id) / "hparams").string());
    for (const auto& p : space_.params) {
      const auto& v = t.config.at(p.name);
      hp.scalar("hp/" + p.name, v.is_number() ? v.get<double>() : double(p.index_of(v)), t.id);
    }
    const double shown = o_.objective == "val_loss" ? -t.objective : t.objective;
    hp.scalar("objective/" + o_.objective, shown, t.id);
    if (!search_tb_) search_tb_ = std::make_unique<io::EventWriter>((work_ / "search").string());
    best_seen_ = std::max(best_seen_, t.objective);
    search_tb_->scalar("objective/" + o_.objective, shown, t.id);
    search_tb_->scalar("best/" + o_.objective,
                       o_.objective == "val_loss" ? -best_seen_ : best_seen_, t.id);
  }

  /// --trial-timeout (local backend; an MPI worker times its own trial).
  void enforce_timeouts() {
    if (o_.trial_timeout <= 0) return;
    for (auto& t : trials_)
      if (t.state == TrialState::running && t.pid > 0 && !t.timed_out &&
          now_s() - t.started > o_.trial_timeout)
        t.timed_out = true, kill(t.pid, SIGKILL);
  }

  void reap() {
    reaped_ = false;
    int status = 0;
    const pid_t pid = waitpid(-1, &status, WNOHANG);
    if (pid <= 0) return;
    reaped_ = true;
    if (compiling_ && pid == compile_pid_) return compile_step_done(status);
    for (auto& t : trials_)
      if (t.state == TrialState::running && t.pid == pid) return trial_done(t, status);
  }

  int stop_children() {
    stop_workers();
    for (auto& t : trials_)
      if (t.state == TrialState::running && t.pid > 0) kill(t.pid, SIGTERM);
    if (compiling_) kill(compile_pid_, SIGTERM);
    while (wait(nullptr) > 0) {
    }
    std::fprintf(stderr, "cacc-tune: interrupted; `--resume` continues from %s\n",
                 (work_ / "trials.jsonl").c_str());
    return 130;
  }

  // -- the MPI backend: rank 0's side (the workers' is tune/mpi.hpp) -------------------------
  bool mpi() const { return o_.backend == "mpi"; }

  struct Worker {
    int rank = 0;
    bool alive = true;
    int trial = -1; ///< running, or -1: free
    double last_heard = 0, compile_s = 0, latency_s = 0, train_s = 0, lost_at = 0;
    int trials = 0;
  };

#ifdef CACC_WITH_MPI
  Worker* free_worker() {
    for (auto& w : workers_)
      if (w.alive && w.trial < 0) return &w;
    return nullptr;
  }
  Worker& worker(int rank) { return workers_.at(std::size_t(rank - 1)); }

  /// Hands pending trials to free workers: with the candidate's compile if nobody has built it
  /// and its latency if nobody has measured it (the worker rejects it against the budget).
  void start_trials_mpi() {
    for (auto& t : trials_) {
      if (t.state != TrialState::pending) continue;
      Candidate& c = cands_.at(t.hash);
      if (c.state == Candidate::failed) {
        fail(t, &c, c.error);
        continue;
      }
      if (c.state == Candidate::compiling) continue; // a worker is building it
      if (c.state == Candidate::ready && over_latency_budget(c)) {
        reject(t, c);
        continue;
      }
      Worker* w = free_worker();
      if (!w) return;
      const fs::path dir = work_ / "trials" / std::to_string(t.id);
      json job = {{"trial_id", t.id},
                  {"budget_us", o_.latency_budget_us},
                  {"threads", o_.threads},
                  {"timeout_s", o_.trial_timeout}};
      job["train"] = {{"argv", trial_argv(t, c)}, {"log", (dir / "log.txt").string()}};
      if (c.state == Candidate::absent) {
        const CompileJob j = compile_job(c);
        job["compile"] = {{"cc", j.cc},
                          {"ld", j.ld},
                          {"log", j.log.string()},
                          {"tmp", j.tmp.string()},
                          {"binary", j.binary.string()}};
        c.state = Candidate::compiling, c.builder = w->rank;
      }
      if (!c.latency_us)
        job["latency"] = {{"argv", latency_argv(c)}, {"log", (dir / "latency.log").string()}};
      t.worker = w->rank, w->trial = t.id, w->last_heard = now_s();
      tune::mpi::send(w->rank, tune::mpi::job, job);
      started(t, c);
    }
  }

  void poll_workers() {
    reaped_ = false;
    const double now = now_s();
    while (auto m = tune::mpi::poll()) {
      reaped_ = true;
      Worker& w = worker(m->from);
      if (!w.alive) continue; // given up for lost: its trial is someone else's now
      w.last_heard = now;
      if (m->tag == tune::mpi::result) on_result(w, m->body);
    }
    for (auto& w : workers_)
      if (w.alive && w.trial >= 0 && now - w.last_heard > o_.worker_timeout) lose(w);
    if (now - last_ping_ > o_.worker_timeout / 6) {
      for (const auto& w : workers_)
        if (w.alive) tune::mpi::send(w.rank, tune::mpi::ping, json());
      last_ping_ = now;
    }
    if (!free_worker() &&
        std::none_of(workers_.begin(), workers_.end(), [](const Worker& w) { return w.alive; }))
      throw Error("every worker rank is lost; `--resume` continues the search from " +
                  (work_ / "trials.jsonl").string());
  }

  void on_result(Worker& w, const json& r) {
    Trial* t = find(r.at("trial_id").get<int>());
    w.trial = -1, ++w.trials;
    if (!t || t->state != TrialState::running) return;
    Candidate& c = cands_.at(t->hash);
    if (r.contains("compile")) {
      const int st = r["compile"].at("status");
      const double sec = r["compile"].at("seconds");
      w.compile_s += sec;
      if (st != 0) {
        compile_failed(c, st, sec);
        return fail(*t, &c, c.error);
      }
      compiled(c, sec);
    }
    w.latency_s += r.value("latency_seconds", 0.0);
    if (r.contains("latency_error")) {
      return fail(*t, &c,
                  "latency measurement of " + c.type +
                      " failed: " + r["latency_error"].get<std::string>());
    }
    if (r.contains("latency_us")) set_latency(c, r["latency_us"].get<double>());
    if (r.value("rejected", false)) return reject(*t, c);
    const json& tr = r.at("train");
    w.train_s += tr.at("seconds").get<double>();
    t->timed_out = tr.value("timed_out", false);
    trial_done(*t, tr.at("status").get<int>(), tr.at("seconds").get<double>());
  }

  void lose(Worker& w) {
    w.alive = false, w.lost_at = now_s();
    lost_ranks.insert(w.rank), done_ranks.insert(w.rank);
    --o_.jobs;
    const std::string why = "worker rank " + std::to_string(w.rank) + " lost (silent for " +
                            std::to_string(int(o_.worker_timeout)) + " s, --worker-timeout)";
    std::printf("[rank %d] lost\n", w.rank);
    Trial* t = find(w.trial);
    w.trial = -1;
    if (!t) return;
    Candidate& c = cands_.at(t->hash);
    if (c.state == Candidate::compiling && c.builder == w.rank) c.state = Candidate::absent;
    t->timed_out = false;
    if (retry(*t, why)) return;
    t->train_seconds = now_s() - t->started;
    fail(*t, &c, why);
  }

  void stop_workers() {
    for (auto& w : workers_)
      if (w.alive)
        tune::mpi::send(w.rank, tune::mpi::stop, {{"finalize", lost_ranks.empty()}}),
            w.alive = false, done_ranks.insert(w.rank);
  }
#else
  void start_trials_mpi() {}
  void poll_workers() {}
  void stop_workers() {}
#endif

public:
  /// MPI: ranks 1..n-1 work for this one.
  void use_workers(int n) {
    for (int r = 1; r <= n; ++r) workers_.push_back(Worker{r});
    o_.jobs = n;
  }
  static inline std::set<int> lost_ranks; ///< MPI ranks given up for lost (never finalised with)
  static inline std::set<int> done_ranks; ///< MPI ranks stopped or lost

private:
  /// Where each worker's time went (MPI): lines for the summary and the report.
  std::vector<std::string> worker_report(double wall) const {
    std::vector<std::string> out;
    double sc = 0, sl = 0, st = 0, sw = 0;
    char b[256];
    for (const auto& w : workers_) {
      const double life = (w.lost_at > 0 ? w.lost_at - started_ : wall);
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

  // -- the optimisers -------------------------------------------------------------------------
  /// How many trials may wait beyond those running: one, so the next candidate compiles while
  /// the current ones train.
  /// MPI: also one more for each free worker while pending trials wait for a candidate another
  /// worker compiles (so the free one can compile the next shape instead of idling).
  int wanted() const {
    int open = 0, waiting = 0, free = 0;
    for (const auto& t : trials_) {
      open += t.state == TrialState::pending || t.state == TrialState::running;
      waiting += t.state == TrialState::pending && cands_.at(t.hash).state == Candidate::compiling;
    }
    for (const auto& w : workers_) free += w.alive && w.trial < 0;
    return o_.jobs + 1 - open + std::min(free, waiting);
  }
  /// The proposer's trials to add (docs/tuning.md, "Trials"; cacc/tune/proposer.hpp).
  void propose() {
    tune::Trials view;
    for (const auto& t : trials_) view.push_back(&t);
    const int room = wanted();
    for (auto& p : proposer_->propose(view, {room, room - o_.jobs}))
      add_trial(std::move(p.config), p.epochs, p.bracket, p.round, p.parent);
  }

  Trial* find(int id) {
    for (auto& t : trials_)
      if (t.id == id) return &t;
    return nullptr;
  }

  // -- the end --------------------------------------------------------------------------------
  int finish() {
    const double wall = now_s() - started_;
    const Trial* best = nullptr;
    for (const auto& t : trials_)
      if (t.state == TrialState::completed &&
          (!best || t.objective > best->objective ||
           (t.objective == best->objective && t.epochs > best->epochs)))
        best = &t;
    apps::TuneSummary s;
    s.objective = o_.objective, s.optimiser = o_.optimiser;
    s.wall_seconds = wall, s.compile_seconds = compile_total_, s.train_seconds = train_total_;
    s.compiled = compiled_;
    s.notes = worker_report(wall);
    for (const auto& t : trials_) {
      apps::TuneRow row{t.id,
                        config_str(t.config),
                        tune::name(t.state),
                        t.epochs,
                        t.objective,
                        t.train_seconds,
                        NAN,
                        NAN,
                        t.bracket,
                        t.round};
      const Candidate& c = cands_.at(t.hash);
      row.compile_seconds = c.compile_seconds;
      if (c.latency_us) row.latency_us = *c.latency_us;
      s.rows.push_back(row);
    }
    if (best) {
      s.best_id = best->id, s.best_config = config_str(best->config);
      s.best_objective = best->objective;
      const fs::path from = work_ / "trials" / std::to_string(best->id) / "model.h5";
      const fs::path model = o_.model.empty() ? work_ / "best.h5" : fs::path(o_.model);
      io::write_atomically(model.string(), [&](const std::string& tmp) {
        fs::copy_file(from, tmp, fs::copy_options::overwrite_existing);
      });
      s.best_model = model.string();
      Candidate& c = cands_.at(best->hash);
      std::vector<std::string> a = {c.binary};
      a.insert(a.end(), c.extra.begin(), c.extra.end());
      const fs::path hpp = fs::path(model).replace_extension(".hpp");
      a.insert(a.end(), {"--model", model.string(), "--export-header", hpp.string(), "--namespace",
                         "tuned_model"});
      const fs::path log = work_ / "export.log";
      if (tune::run_and_wait(a, log) != 0)
        throw Error("exporting the best model failed: " + tail_of(log));
      s.best_header = hpp.string();
      // what --train pred runs: the best model's own trial trainer
      const json best_j = {{"trial_id", best->id},         {"config", best->config},
                           {"objective", best->objective}, {"model", model.string()},
                           {"binary", c.binary},           {"arguments", c.extra}};
      io::write_text_atomically((work_ / "best.json").string(),
                                [&](std::ostream& os) { os << best_j.dump(1) << "\n"; });
    }
    apps::write_tune_report(work_.string(), s);
    std::printf("%s", apps::tune_summary_text(s).c_str());
    if (!best) {
      std::fprintf(stderr, "cacc-tune: error: no trial completed (see %s)\n",
                   (work_ / "trials.jsonl").c_str());
      return 1;
    }
    return 0;
  }

  Options o_;
  tune::Space space_;
  std::string space_text_;
  tune::Toolchain tc_;
  fs::path bin_dir_, work_, cache_;
  int classes_;
  std::map<std::string, Candidate> cands_;
  std::vector<Trial> trials_;
  std::map<std::string, tune::TrialRecord> done_; ///< finished trials on record, by key()
  tune::TrialLog log_{fs::path()};
  int next_id_ = 0, compiled_ = 0;
  struct {
    std::string hash;
    std::vector<std::string> link;
    double started = 0;
  } compile_;
  pid_t compile_pid_ = -1;
  bool compiling_ = false, linking_ = false, reaped_ = false;
  double started_ = 0, compile_total_ = 0, train_total_ = 0, earlier_wall_ = 0;
  std::unique_ptr<tune::Proposer> proposer_;
  std::unique_ptr<io::EventWriter> search_tb_;
  double best_seen_ = -INFINITY;
  std::vector<Worker> workers_;
  double last_ping_ = 0;
};

int classes_of(const std::string& dataset) {
  if (fs::is_directory(dataset)) return int(data::read_labels(dataset).size());
  h5::File f = h5::File::open(dataset);
  return int(h5::read_string_attrs(f.id(), "classes", dataset).size());
}

int tune_main(Options& o, int workers);
int mpi_main(Options& o, int argc, char** argv);

} // namespace

int main(int argc, char** argv) {
  CLI::App app{"cacc-tune: search network shapes and training settings (random search, Bayesian "
               "optimisation, Hyperband); every shape is a compiled trial trainer"};
  Options o;
  app.add_option("--dataset", o.dataset, "dataset (thesis-format directory or .h5 tensors)");
  app.add_option("--space", o.space_path,
                 "search space JSON (default: the thesis's, share/cacc/tune/thesis-space.json)");
  app.add_option("--optimiser", o.optimiser, "random | bayesian | hyperband")
      ->check(CLI::IsMember({"random", "bayesian", "hyperband"}))
      ->capture_default_str();
  app.add_option("--inner-optimiser,--inner_optimiser", o.inner,
                 "fix the training optimiser (adam | sgd | rms); default: searched if the space "
                 "has it")
      ->check(CLI::IsMember({"adam", "sgd", "rms"}));
  app.add_option("--train", o.train,
                 "all: search the whole space; one: only the learning rate of the fixed net; "
                 "none: train the fixed net; pred: predict with the best model found")
      ->check(CLI::IsMember({"all", "one", "none", "pred"}))
      ->capture_default_str();
  app.add_option("--max-trials", o.max_trials, "trials (random, bayesian)")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  app.add_option("--max-epochs", o.max_epochs, "epochs per trial (random, bayesian); R (hyperband)")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  app.add_option("--factor", o.factor, "hyperband's eta")
      ->check(CLI::Range(2, 100))
      ->capture_default_str();
  app.add_option("--initial-points", o.initial_points, "random trials before the GP (bayesian)")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  app.add_option("--acquisition", o.acquisition, "ei | ucb (bayesian)")
      ->check(CLI::IsMember({"ei", "ucb"}))
      ->capture_default_str();
  app.add_option("--objective", o.objective,
                 "val_accuracy | val_loss | kfold (grouped k-fold mean, --kfold) | leave_pair_out "
                 "(pooled accuracy with one fold per (joint, class) pair: a class on a joint "
                 "never seen in training)")
      ->check(CLI::IsMember({"val_accuracy", "val_loss", "kfold", "leave_pair_out"}))
      ->capture_default_str();
  app.add_option("--kfold", o.kfold, "folds of --objective kfold")
      ->check(CLI::Range(2, 20))
      ->capture_default_str();
  app.add_option("--latency-budget-us", o.latency_budget_us,
                 "reject candidates whose batch-1 inference takes longer (0: no budget)")
      ->check(CLI::NonNegativeNumber);
  app.add_option("--work-dir", o.work_dir, "where everything goes")->capture_default_str();
  app.add_option("--cache-dir", o.cache_dir, "compiled candidates (default: WORK_DIR/cache)");
  app.add_option("--model", o.model, "the best model (default: WORK_DIR/best.h5)");
  app.add_flag("--resume", o.resume, "continue the search in --work-dir");
  app.add_option("--jobs", o.jobs, "trials at a time")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  app.add_option("--threads", o.threads, "threads per trial (default: cores / jobs)");
  app.add_option("--seed", o.seed, "seed of the search and the trials")->capture_default_str();
  app.add_option("--trial-args", o.trial_args,
                 "more flags for every trial (cacc-train's, e.g. \"--batch-size 64\")");
  app.add_option("--split", o.split, "the split --train pred classifies (Train | Test | Predict)")
      ->check(CLI::IsMember({"Train", "Test", "Predict"}))
      ->capture_default_str();
  app.add_flag("--dry-run", o.dry_run, "print the plan (hyperband: its schedule) and stop");
  app.add_option("--backend", o.backend,
                 "local: trials are child processes (--jobs); mpi: rank 0 searches, ranks 1..N-1 "
                 "compile and train (mpirun -np N cacc-tune ... --backend mpi)")
      ->check(CLI::IsMember({"local", "mpi"}))
      ->capture_default_str();
  app.add_option("--trial-timeout", o.trial_timeout,
                 "seconds a trial may train before it is killed and failed (0: no limit)")
      ->check(CLI::NonNegativeNumber);
  app.add_option("--retries", o.retries,
                 "runs again of a trial that timed out or whose worker was lost")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  app.add_option("--worker-timeout", o.worker_timeout,
                 "mpi: seconds of silence after which a worker (or, for a worker, rank 0) is "
                 "lost; heartbeats every sixth of it")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  app.footer(
      "Example:\n  cacc-tune --dataset ds.h5 --optimiser bayesian --max-trials 10 --work-dir bo");
  cacc::apps::standard_flags(app, argv[0]);
  CLI11_PARSE(app, argc, argv);
  if (o.backend == "mpi") {
#ifdef CACC_WITH_MPI
    return mpi_main(o, argc, argv);
#else
    std::cerr << "cacc-tune: error: --backend mpi: this cacc-tune was built without MPI (install "
                 "libopenmpi-dev and openmpi-bin, then build again)\n";
    return 1;
#endif
  }
  return tune_main(o, 0);
}

namespace {

int tune_main(Options& o, int workers) {
  try {
    if (o.optimiser == "hyperband" && o.dry_run) {
      for (const auto& r : tune::hyperband_schedule(o.max_epochs, o.factor))
        std::printf("bracket=%d round=%d configs=%d epochs=%d\n", r.bracket, r.round, r.configs,
                    r.epochs);
      return 0;
    }
    const fs::path exe = fs::canonical("/proc/self/exe");
    const fs::path bin_dir = exe.parent_path(), share = bin_dir.parent_path() / "share" / "cacc";
    if (o.train == "pred") { // the best model of a finished search, by its own trial trainer
      if (o.dataset.empty()) throw Error("--train pred needs --dataset");
      const fs::path bj = fs::path(o.work_dir) / "best.json";
      if (!fs::exists(bj))
        throw Error(bj.string() + " does not exist: run a search first (--train all|one|none)");
      json b;
      try {
        b = json::parse(read_file(bj));
      } catch (const json::exception&) {
        throw Error(bj.string() + ": corrupt (not JSON)");
      }
      std::vector<std::string> a = {b.at("binary").get<std::string>()};
      for (const auto& x : b.at("arguments")) a.push_back(x.get<std::string>());
      const std::string model = o.model.empty() ? b.at("model").get<std::string>() : o.model;
      a.insert(a.end(), {"--model", model, "--dataset", o.dataset, "--predict-split", o.split,
                         "--predictions", (fs::path(o.work_dir) / "predictions").string()});
      std::vector<char*> args;
      for (auto& x : a) args.push_back(x.data());
      args.push_back(nullptr);
      execv(args[0], args.data());
      throw Error("cannot run " + a[0] + ": " + std::strerror(errno));
    }
    if (o.dataset.empty()) throw Error("--dataset is required");
    if (!fs::exists(o.dataset)) throw Error(o.dataset + ": no such dataset");
    if (o.space_path.empty()) {
      o.space_path = (share / "tune" / "thesis-space.json").string();
    }
    const std::string space_text = read_file(o.space_path);
    tune::Space space = tune::Space::load(o.space_path);
    if (!o.inner.empty()) { // fixed: in the space, or passed to every trial
      if (space.has("optimiser"))
        space.fix("optimiser", o.inner);
      else
        o.trial_args += " --inner-optimiser " + o.inner;
    }
    if (o.train == "one" || o.train == "none") {   // the thesis's fixed net: its own shape and
      std::vector<std::string> drop = {"dropout"}; // dropouts; --train none: Keras' defaults
      for (const auto& p : space.params)
        if (p.shape || (o.train == "none" && p.name != "optimiser")) drop.push_back(p.name);
      space.drop(drop);
      if (o.train == "one") {
        if (!space.has("learning_rate")) throw Error(o.space_path + " has no learning_rate");
        space.search_only({"learning_rate"});
      } else {
        space.search_only({});
      }
    }
    if (o.optimiser == "bayesian" && space.encode(space.defaults()).empty())
      throw Error("nothing to search: every parameter has one value");
    if (o.dry_run) {
      std::printf("optimiser=%s train=%s configurations=%zu trials=%d epochs=%d\n",
                  o.optimiser.c_str(), o.train.c_str(), space.size(), o.max_trials, o.max_epochs);
      return 0;
    }
    fs::path tc_path = share / "tune" / "toolchain.txt";
    if (const char* e = std::getenv("CACC_TUNE_TOOLCHAIN")) tc_path = e;
    if (!fs::exists(tc_path))
      throw Error(tc_path.string() + " is missing: cacc-tune runs from the build tree it was "
                                     "built in (it compiles candidates with that tree's flags)");
    tune::Toolchain tc = tune::Toolchain::load(tc_path);
    const int classes = classes_of(o.dataset);
    std::vector<std::string> fixed;
    if (o.objective == "kfold") fixed = {"--kfold", std::to_string(o.kfold)};
    if (o.objective == "leave_pair_out") fixed = {"--cv", "leave-pair-out"};
    tune::check_trial_flags(bin_dir / "cacc-train", space, o.space_path, o.dataset, o.trial_args,
                            fixed);
    std::signal(SIGINT, on_signal);
    std::signal(SIGTERM, on_signal);
    Tuner t(o, std::move(space), space_text, std::move(tc), bin_dir, classes);
    if (workers > 0) t.use_workers(workers);
    return t.run();
  } catch (const std::exception& e) {
    std::cerr << "cacc-tune: error: " << e.what() << "\n";
    return 1;
  }
}

#ifdef CACC_WITH_MPI
/// `--backend mpi`: rank 0 runs the search (tune_main), every other rank a worker.
int mpi_main(Options& o, int argc, char** argv) {
  MPI_Init(&argc, &argv);
  int rank = 0, size = 1;
  MPI_Comm_rank(MPI_COMM_WORLD, &rank);
  MPI_Comm_size(MPI_COMM_WORLD, &size);
  // the workers on this node share its cores
  MPI_Comm node;
  MPI_Comm_split_type(MPI_COMM_WORLD, MPI_COMM_TYPE_SHARED, rank, MPI_INFO_NULL, &node);
  int local = 0, leader_here = rank == 0, leaders = 0;
  MPI_Comm_size(node, &local);
  MPI_Allreduce(&leader_here, &leaders, 1, MPI_INT, MPI_MAX, node);
  MPI_Comm_free(&node);
  int rc = 0;
  if (rank > 0) {
    rc = tune::mpi::Worker(rank, o.worker_timeout, std::max(1, local - leaders)).run();
  } else if (size < 2) {
    std::cerr << "cacc-tune: error: --backend mpi needs at least 2 ranks (mpirun -np N, N >= 2: "
                 "rank 0 searches, the others train)\n";
    rc = 1;
  } else {
    rc = tune_main(o, size - 1);
    for (int r = 1; r < size; ++r) // those the search never started (an error before it)
      if (!Tuner::done_ranks.count(r))
        tune::mpi::send(r, tune::mpi::stop, {{"finalize", Tuner::lost_ranks.empty()}});
  }
  std::fflush(stdout);
  std::fflush(stderr);
  // a lost worker never reaches MPI_Finalize; waiting for it would hang
  if (!Tuner::lost_ranks.empty()) _exit(rc);
  MPI_Finalize();
  return rc;
}
#endif

} // namespace
