#pragma once
/// \file
/// A search (docs/tuning.md): a proposer adds trials, the search hands each to an executor with
/// what its candidate still needs (a build, a latency measurement), reads back what happened,
/// keeps trials.jsonl, resumes from it, and writes TensorBoard's runs. Where candidates come
/// from (Candidates: a compiled trainer per shape) and where trials run (Executor) are given to
/// it, so the same search runs over child processes, MPI ranks or a test's script.
#include "cacc/core/error.hpp"
#include "cacc/io/atomic.hpp"
#include "cacc/io/tensorboard.hpp"
#include "cacc/tune/executor.hpp"
#include "cacc/tune/lock.hpp"
#include "cacc/tune/proposer.hpp"
#include "cacc/tune/space.hpp"
#include "cacc/tune/toolchain.hpp" // read_text
#include "cacc/tune/trial.hpp"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <optional>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

namespace cacc::tune {

/// What a search is asked to do (cacc-tune's flags).
struct SearchOptions {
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

  /// The fixed thesis net (--train one | none) instead of the space's shapes.
  bool fixed_net() const { return train == "one" || train == "none"; }
  /// The trial trainer's flags that make it report the objective (--kfold K, --cv ...).
  std::vector<std::string> objective_flags() const {
    if (objective == "kfold") return {"--kfold", std::to_string(kfold)};
    if (objective == "leave_pair_out") return {"--cv", "leave-pair-out"};
    return {};
  }
};

/// The space as the options narrow it: --inner-optimiser fixes the optimiser (in the space, or
/// as a flag of every trial); the thesis's fixed net (--train one | none) drops the shape and the
/// dropouts and searches the learning rate alone (one) or nothing, Keras' defaults (none).
inline void narrow_space(SearchOptions& o, Space& space) {
  if (!o.inner.empty()) {
    if (space.has("optimiser"))
      space.fix("optimiser", o.inner);
    else
      o.trial_args += " --inner-optimiser " + o.inner;
  }
  if (!o.fixed_net()) return;
  std::vector<std::string> drop = {"dropout"};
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

/// The proposer the options ask for (the space must outlive it).
inline std::unique_ptr<Proposer> make_proposer(const SearchOptions& o, const Space& space) {
  using B = BayesianProposer;
  if (o.optimiser == "hyperband")
    return std::make_unique<HyperbandProposer>(space, o.max_epochs, o.factor, o.seed);
  if (o.train == "none") return std::make_unique<FixedProposer>(space, o.max_epochs);
  if (o.optimiser == "bayesian")
    return std::make_unique<B>(space, o.max_trials, o.max_epochs, o.initial_points,
                               o.acquisition == "ucb" ? B::Acquisition::upper_confidence_bound
                                                      : B::Acquisition::expected_improvement,
                               o.seed);
  return std::make_unique<RandomProposer>(space, o.max_trials, o.max_epochs, o.seed);
}

/// "k=v k=v": a configuration as the trial lines print it.
inline std::string config_str(const Config& c) {
  std::string s;
  for (const auto& [k, v] : c.items()) s += (s.empty() ? "" : " ") + k + "=" + flag_text(v);
  return s;
}

/// A compiled trial trainer for one shape, as the search tracks it.
struct Candidate {
  std::string hash, type, binary;
  std::vector<std::string> extra; ///< arguments before the trainer's own (--net thesis)
  enum State { absent, building, ready, failed } state = absent;
  double compile_seconds = 0;
  std::optional<double> latency_us;
  std::string error, build_log;
  bool cached = false; ///< built before this search
  int builder = -1;    ///< the trial whose job builds it
  int measuring = -1;  ///< the trial whose job measures its latency
};

/// Where candidates come from: a configuration's shape as a compiled trainer.
class Candidates {
public:
  virtual ~Candidates() = default;
  /// The candidate of a configuration's shape: one object per shape, found in a cache if built
  /// before.
  virtual Candidate& of(const Config& config) = 0;
  /// Its build (writes what the build reads); sets build_log.
  virtual Build build(Candidate& c) = 0;
  /// Keeps a measured latency with the built candidate.
  virtual void keep_latency(Candidate& c, double us) = 0;
  /// Its build succeeded (e.g. to record the built program's digest).
  virtual void built(Candidate&) {}
};

/// The end of a search: every trial, the best, the time spent.
struct TrialRow {
  int id = 0;
  std::string config, status;
  int epochs = 0;
  double objective = NAN, train_seconds = 0, compile_seconds = NAN, latency_us = NAN;
  int bracket = -1, round = -1;
};
struct SearchSummary {
  std::string optimiser, objective, best_config, best_model, best_header;
  std::vector<TrialRow> rows;
  int best_id = -1, compiled = 0;
  double best_objective = NAN, wall_seconds = 0, compile_seconds = 0, train_seconds = 0;
  std::vector<std::string> notes; ///< more lines (MPI: where each worker's time went)
};

/// What a search hands back.
struct SearchResult {
  SearchSummary summary;
  std::optional<TrialRecord> best; ///< none: no trial completed
  const Candidate* best_candidate = nullptr;
  bool interrupted = false;
};

class Search {
public:
  /// `stop`, when set by a signal handler, interrupts the search. The space, the candidates
  /// and the executor must outlive it.
  Search(SearchOptions o, const Space& space, std::string space_text, Candidates& candidates,
         Executor& executor, const volatile std::sig_atomic_t* stop = nullptr)
      : o_(std::move(o)), space_(space), space_text_(std::move(space_text)), cands_(candidates),
        exec_(executor), stop_(stop) {
    work_ = std::filesystem::absolute(o_.work_dir).lexically_normal();
    log_ = TrialLog(work_ / "trials.jsonl");
    proposer_ = make_proposer(o_, space_);
  }

  /// What identifies a search: a work directory holds one (search.json).
  static nlohmann::json identity(const SearchOptions& o, const std::string& space_text) {
    namespace fs = std::filesystem;
    return {{"dataset", fs::absolute(o.dataset).lexically_normal().string()},
            {"space", nlohmann::json::parse(space_text)},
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

  /// Runs the search to its end (or to an interrupt) and copies the best model into place.
  SearchResult run() {
    prepare_work_dir();
    log_experiment();
    started_ = now_s() - earlier_wall_; // a resumed search's clock goes on from its last record
    std::printf("cacc-tune: %s search over %zu configurations (%s), %s; work dir %s\n",
                o_.optimiser.c_str(), space_.size(), o_.train.c_str(), o_.objective.c_str(),
                work_.c_str());
    while (true) {
      if (stop_ && *stop_) {
        exec_.interrupt();
        SearchResult r;
        r.interrupted = true;
        return r;
      }
      propose();
      start_trials();
      if (running() == 0 && !pending_work()) {
        propose(); // a rejected or recorded trial may have freed a place
        if (!pending_work()) break;
        continue;
      }
      for (const Event& e : exec_.poll()) on_event(e);
    }
    return finish();
  }

private:
  using Json = nlohmann::json;
  using Path = std::filesystem::path;

  static double now_s() {
    return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch())
        .count();
  }

  /// A trial as the search runs it.
  struct Trial : TrialRecord {
    Candidate* candidate = nullptr; ///< the store's, for the search's life
    double started = 0;
    int attempts = 0;
  };

  // -- the work directory ---------------------------------------------------------------------
  void prepare_work_dir() {
    namespace fs = std::filesystem;
    const Json id = identity(o_, space_text_);
    const Path sj = work_ / "search.json";
    // One search a work directory: locked before anything in it is read or written.
    if (fs::is_directory(work_)) lock_.emplace(work_);
    if (fs::exists(sj)) {
      if (!o_.resume)
        throw Error(work_.string() + " holds a search already: --resume continues it, or choose "
                                     "another --work-dir");
      Json old;
      try {
        old = Json::parse(read_text(sj));
      } catch (const Json::exception&) {
        throw Error(sj.string() + ": corrupt (not JSON)");
      }
      for (const auto& [k, v] : id.items())
        if (!old.contains(k) || old[k] != v)
          throw Error(work_.string() + " holds a different search (" + k + ": " +
                      (old.contains(k) ? old[k].dump() : "absent") + " there, " + v.dump() +
                      " here)");
      load_log();
    } else {
      const auto others = [&] { // anything in it but the lock
        std::error_code ec;
        for (fs::directory_iterator it(work_, ec), end; !ec && it != end; it.increment(ec))
          if (it->path().filename() != WorkDirLock::file_name) return true;
        return false;
      };
      if (fs::exists(work_) && others() && !o_.resume)
        throw Error(work_.string() + " exists and is not a cacc-tune work dir");
      // Without search.json nothing says which search the trials belong to: rerunning them
      // under their old ids would overwrite trials/0..N.
      if (fs::exists(work_ / "trials.jsonl") || fs::exists(work_ / "trials"))
        throw Error(sj.string() + " is missing: " + work_.string() +
                    " holds trials of an unknown search (restore search.json, or choose another "
                    "--work-dir)");
      fs::create_directories(work_);
      if (!lock_) lock_.emplace(work_);
      io::write_text_atomically(sj.string(), [&](std::ostream& os) { os << id.dump(1) << "\n"; });
    }
    fs::create_directories(work_ / "trials");
    fs::create_directories(work_ / "candidates");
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

  void log_state(const Trial& t) {
    const Candidate& c = cand(t);
    LineContext x;
    x.elapsed_seconds = now_s() - started_, x.time = std::time(nullptr);
    x.compile_seconds = c.compile_seconds, x.compile_cached = c.cached, x.latency_us = c.latency_us;
    log_.append(log_line(t, x));
  }

  static Candidate& cand(const Trial& t) { return *t.candidate; }
  Path trial_dir(int id) const { return work_ / "trials" / std::to_string(id); }
  bool loss() const { return o_.objective == "val_loss"; }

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
  Trial* find(int id) {
    for (auto& t : trials_)
      if (t.id == id) return &t;
    return nullptr;
  }

  /// How many trials may wait beyond those running: one, so that the next candidate builds while
  /// the current ones train; and one more for each idle slot while pending trials wait for a
  /// candidate being built (an idle MPI worker can build the next shape meanwhile).
  int wanted() const {
    int open = 0, waiting = 0;
    for (const auto& t : trials_) {
      open += t.state == TrialState::pending || t.state == TrialState::running;
      waiting += t.state == TrialState::pending && cand(t).state == Candidate::building;
    }
    return exec_.slots() + 1 - open + std::min(exec_.idle(), waiting);
  }

  /// The proposer's trials to add (docs/tuning.md, "Trials"; cacc/tune/proposer.hpp). One
  /// finished before (same config, epochs, bracket, round) is taken as it was.
  void propose() {
    Trials view;
    for (const auto& t : trials_) view.push_back(&t);
    const int room = wanted();
    for (auto& p : proposer_->propose(view, {room, room - exec_.slots()})) {
      Trial t;
      t.config = std::move(p.config), t.epochs = p.epochs, t.bracket = p.bracket, t.round = p.round,
      t.parent = p.parent;
      if (auto it = done_.find(t.key()); it != done_.end()) {
        static_cast<TrialRecord&>(t) = it->second;
        std::printf("[trial %d] %s: %s on record (objective %.4f)\n", t.id,
                    config_str(t.config).c_str(), name(t.state).c_str(), t.objective);
      } else {
        t.id = next_id_++;
      }
      t.candidate = &cands_.of(t.config);
      t.hash = t.candidate->hash;
      trials_.push_back(std::move(t));
    }
  }

  bool over_budget(const Candidate& c) const {
    return o_.latency_budget_us > 0 && c.latency_us && *c.latency_us > o_.latency_budget_us;
  }

  /// Hands pending trials to the executor, with their candidate's build and latency measurement
  /// if nobody has done or is doing them; a trial whose candidate another job builds or measures
  /// waits for it.
  void start_trials() {
    for (auto& t : trials_) {
      if (t.state != TrialState::pending) continue;
      Candidate& c = cand(t);
      if (c.state == Candidate::failed) {
        fail(t, c.error);
        continue;
      }
      if (c.state == Candidate::building || c.measuring >= 0) continue;
      if (over_budget(c)) {
        reject(t);
        continue;
      }
      if (!exec_.can_start(c.state == Candidate::absent)) continue;
      Job j;
      j.trial = t.id, j.budget_us = o_.latency_budget_us, j.threads = o_.threads,
      j.timeout_s = o_.trial_timeout;
      if (c.state == Candidate::absent) {
        j.build = cands_.build(c);
        c.state = Candidate::building, c.builder = t.id;
        std::printf("[compile] %s: %s\n", c.hash.c_str(), c.type.c_str());
      }
      if (!c.latency_us) {
        std::vector<std::string> a = {c.binary};
        a.insert(a.end(), c.extra.begin(), c.extra.end());
        a.push_back("--measure-latency");
        j.latency = Command{a, (work_ / "candidates" / (c.hash + ".latency.log")).string()};
        c.measuring = t.id;
      }
      const bool building = c.state == Candidate::building;
      j.train = Command{trial_argv(t, c), (trial_dir(t.id) / "log.txt").string()};
      t.state = TrialState::running, t.started = now_s(), ++t.attempts;
      log_state(t);
      std::printf(
          "[trial %d] %s: %s %d epochs%s (candidate %s)\n", t.id, config_str(t.config).c_str(),
          building ? "compiling, then training" : "training", t.epochs,
          t.parent >= 0 ? (" from trial " + std::to_string(t.parent)).c_str() : "", c.hash.c_str());
      std::fflush(stdout);
      exec_.start(std::move(j));
    }
  }

  /// A trial's command line (without --threads) in its freshly made folder.
  std::vector<std::string> trial_argv(const Trial& t, const Candidate& c) {
    namespace fs = std::filesystem;
    const Path dir = trial_dir(t.id);
    fs::remove_all(dir);
    fs::create_directories(dir);
    std::vector<std::string> a = {c.binary};
    a.insert(a.end(), c.extra.begin(), c.extra.end());
    a.insert(a.end(), {"--dataset", o_.dataset, "--model", (dir / "model.h5").string(), "--result",
                       (dir / "result.json").string(), "--log-dir", dir.string(), "--epochs",
                       std::to_string(t.epochs), "--patience", "0", "--monitor",
                       loss() ? "val_loss" : "val_accuracy", "--seed", std::to_string(o_.seed),
                       "--checkpoint", (dir / "checkpoint.h5").string()});
    if (t.parent >= 0) { // Hyperband: go on from the previous round's state
      fs::copy_file(trial_dir(t.parent) / "checkpoint.h5", dir / "checkpoint.h5",
                    fs::copy_options::overwrite_existing);
      a.push_back("--resume");
    }
    for (const auto& f : o_.objective_flags()) a.push_back(f);
    // A short trial validates the weights it trained, not an average still half their start
    // (rank correlation of 3-epoch with 27-epoch validation accuracy 0.42 without, 0.67 with:
    // docs/tuning.md, "Short trials").
    a.push_back("--ema-warmup");
    for (const auto& p : space_.params) {
      if (p.shape) continue;
      a.push_back(p.flag);
      a.push_back(flag_text(t.config.at(p.name)));
    }
    std::istringstream extra(o_.trial_args);
    for (std::string w; extra >> w;) a.push_back(w);
    std::ofstream cmd(dir / "command.txt");
    for (const auto& w : a) cmd << w << " ";
    cmd << "\n";
    return a;
  }

  void fail(Trial& t, std::string error) {
    t.state = TrialState::failed, t.error = std::move(error);
    log_state(t);
    std::printf("[trial %d] failed: %s\n", t.id, t.error.c_str());
  }

  void reject(Trial& t) {
    const Candidate& c = cand(t);
    t.state = TrialState::rejected;
    t.error = "latency " + std::to_string(*c.latency_us) + " us over the budget of " +
              std::to_string(o_.latency_budget_us) + " us";
    log_state(t);
    std::printf("[trial %d] %s: rejected (%s)\n", t.id, config_str(t.config).c_str(),
                t.error.c_str());
  }

  /// A trial that timed out or lost its runner: pending again while --retries allows.
  bool retry(Trial& t, const std::string& why) {
    if (t.attempts > o_.retries) return false;
    t.state = TrialState::retrying, t.error = why;
    log_state(t);
    std::printf("[trial %d] %s; run again (attempt %d of %d)\n", t.id, why.c_str(), t.attempts + 1,
                o_.retries + 1);
    t.state = TrialState::pending, t.error.clear();
    return true;
  }

  // -- what the executor reports --------------------------------------------------------------
  void on_event(const Event& e) {
    Trial* t = find(e.trial);
    if (!t || t->state != TrialState::running) return;
    Candidate& c = cand(*t);
    switch (e.kind) {
    case Event::built:
      c.builder = -1, c.compile_seconds = e.seconds;
      if (e.status != 0) {
        c.state = Candidate::failed, c.measuring = -1;
        c.error = "compile of " + c.type + " failed (" + describe_status(e.status) +
                  "): " + tail_of(c.build_log, 8) + " [" + c.build_log + "]";
        std::printf("[compile] %s FAILED: see %s\n", c.hash.c_str(), c.build_log.c_str());
        return fail(*t, c.error);
      }
      try {
        cands_.built(c);
      } catch (const std::exception& x) {
        c.state = Candidate::failed, c.measuring = -1;
        c.error = std::string("the build of ") + c.type + " ended, but: " + x.what();
        std::printf("[compile] %s FAILED: %s\n", c.hash.c_str(), x.what());
        return fail(*t, c.error);
      }
      c.state = Candidate::ready;
      compile_total_ += e.seconds, ++compiled_;
      std::printf("[compile] %s ready in %.1f s\n", c.hash.c_str(), e.seconds);
      return;
    case Event::measured:
      c.measuring = -1;
      if (!e.error.empty())
        return fail(*t, "latency measurement of " + c.type + " failed: " + e.error);
      cands_.keep_latency(c, e.latency_us);
      return;
    case Event::rejected:
      return reject(*t);
    case Event::trained:
      return trained(*t, e);
    case Event::lost:
      if (c.builder == t->id) c.state = Candidate::absent, c.builder = -1;
      if (c.measuring == t->id) c.measuring = -1;
      if (retry(*t, e.error)) return;
      t->train_seconds = now_s() - t->started;
      return fail(*t, e.error);
    }
  }

  void trained(Trial& t, const Event& e) {
    t.train_seconds = e.seconds;
    t.peak_rss_mb = e.peak_rss_mb > 0 ? e.peak_rss_mb : NAN;
    const std::string timeout =
        "timed out after " + std::to_string(int(o_.trial_timeout)) + " s (--trial-timeout)";
    if (e.timed_out && retry(t, timeout)) return;
    train_total_ += t.train_seconds;
    const Path dir = trial_dir(t.id);
    Json r;
    if (e.timed_out) {
      t.state = TrialState::failed, t.error = timeout;
    } else if (e.status != 0) {
      t.state = TrialState::failed,
      // How it ended (the executor's words where it has them, e.g. the OOM killer) and its
      // last output.
          t.error = (e.error.empty() ? describe_status(e.status) : e.error) + "; " +
                    last_output(dir / "log.txt");
    } else {
      try {
        r = Json::parse(read_text(dir / "result.json"));
      } catch (const std::exception& x) {
        t.state = TrialState::failed, t.error = std::string("no result: ") + x.what();
      }
    }
    if (t.state != TrialState::failed) {
      t.metrics = r;
      const Json* v = nullptr;
      if (o_.objective == "kfold" && r.contains("kfold")) v = &r["kfold"]["mean"];
      if (o_.objective == "leave_pair_out" && r.contains("leave_pair_out"))
        v = &r["leave_pair_out"]["pooled"];
      if ((o_.objective == "val_accuracy" || loss()) && r.contains(o_.objective))
        v = &r[o_.objective];
      if (v && v->is_number()) {
        t.objective = loss() ? -v->get<double>() : v->get<double>();
        t.state = TrialState::completed;
      } else {
        t.state = TrialState::failed, t.error = "the result has no " + o_.objective;
      }
    }
    log_state(t);
    const bool ok = t.state == TrialState::completed;
    if (ok) log_tensorboard(t);
    log_session(t, ok);
    if (ok)
      std::printf("[trial %d] completed: %s %.4f in %.0f s\n", t.id, o_.objective.c_str(),
                  shown(t.objective), t.train_seconds);
    else
      std::printf("[trial %d] failed: %s\n", t.id, t.error.c_str());
    std::fflush(stdout);
  }

  double shown(double objective) const { return loss() ? -objective : objective; }

  // -- TensorBoard ----------------------------------------------------------------------------
  /// The HParams tab's experiment (the space's parameters and values; the objective and the
  /// trial trainer's validation curves as metrics), once, at the top of the work dir.
  void log_experiment() {
    for (const auto& e : std::filesystem::directory_iterator(work_))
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
  static io::tb::HValue hvalue(const Json& v) {
    if (v.is_boolean()) return v.get<bool>();
    if (v.is_number()) return v.get<double>();
    return v.is_string() ? v.get<std::string>() : v.dump();
  }
  /// A finished trial as an HParams session (run trials/ID).
  void log_session(const Trial& t, bool success) {
    std::vector<std::pair<std::string, io::tb::HValue>> hp;
    for (const auto& [k, v] : t.config.items()) hp.emplace_back(k, hvalue(v));
    const double end = io::tb::now();
    io::write_hparams_session(trial_dir(t.id).string(), hp, end - t.train_seconds, end, success);
  }
  /// The trial's own runs (trials/ID/train, .../validation) come from the trial trainer; here
  /// its hyper-parameters and objective (trials/ID/hparams: a string as its index among the
  /// parameter's values) and the search's progress (search: objective and best so far, step =
  /// trial id).
  void log_tensorboard(const Trial& t) {
    io::EventWriter hp((trial_dir(t.id) / "hparams").string());
    for (const auto& p : space_.params) {
      const auto& v = t.config.at(p.name);
      hp.scalar("hp/" + p.name, v.is_number() ? v.get<double>() : double(p.index_of(v)), t.id);
    }
    hp.scalar("objective/" + o_.objective, shown(t.objective), t.id);
    if (!search_tb_) search_tb_ = std::make_unique<io::EventWriter>((work_ / "search").string());
    best_seen_ = std::max(best_seen_, t.objective);
    search_tb_->scalar("objective/" + o_.objective, shown(t.objective), t.id);
    search_tb_->scalar("best/" + o_.objective, shown(best_seen_), t.id);
  }

  // -- the end --------------------------------------------------------------------------------
  SearchResult finish() {
    namespace fs = std::filesystem;
    const double wall = now_s() - started_;
    const Trial* best = nullptr;
    for (const auto& t : trials_)
      if (t.state == TrialState::completed &&
          (!best || t.objective > best->objective ||
           (t.objective == best->objective && t.epochs > best->epochs)))
        best = &t;
    SearchResult out;
    SearchSummary& s = out.summary;
    s.objective = o_.objective, s.optimiser = o_.optimiser;
    s.wall_seconds = wall, s.compile_seconds = compile_total_, s.train_seconds = train_total_;
    s.compiled = compiled_;
    s.notes = exec_.report(wall);
    for (const auto& t : trials_) {
      TrialRow row{t.id,          config_str(t.config),
                   name(t.state), t.epochs,
                   t.objective,   t.train_seconds,
                   NAN,           NAN,
                   t.bracket,     t.round};
      const Candidate& c = cand(t);
      row.compile_seconds = c.compile_seconds;
      if (c.latency_us) row.latency_us = *c.latency_us;
      s.rows.push_back(row);
    }
    if (!best) return out;
    s.best_id = best->id, s.best_config = config_str(best->config);
    s.best_objective = best->objective;
    const Path model = o_.model.empty() ? work_ / "best.h5" : Path(o_.model);
    io::write_atomically(model.string(), [&](const std::string& tmp) {
      fs::copy_file(trial_dir(best->id) / "model.h5", tmp, fs::copy_options::overwrite_existing);
    });
    s.best_model = model.string();
    out.best = *best;
    out.best_candidate = &cand(*best);
    return out;
  }

  SearchOptions o_;
  const Space& space_;
  std::string space_text_;
  Candidates& cands_;
  Executor& exec_;
  const volatile std::sig_atomic_t* stop_;
  Path work_;
  std::optional<WorkDirLock> lock_; ///< held from prepare_work_dir to the search's end
  TrialLog log_{Path()};
  std::unique_ptr<Proposer> proposer_;
  std::vector<Trial> trials_;
  std::map<std::string, TrialRecord> done_; ///< finished trials on record, by key()
  int next_id_ = 0, compiled_ = 0;
  double started_ = 0, compile_total_ = 0, train_total_ = 0, earlier_wall_ = 0;
  std::unique_ptr<io::EventWriter> search_tb_;
  double best_seen_ = -INFINITY;
};

} // namespace cacc::tune
