// cacc-tune: the thesis's automated optimisation (KerasTuner's random search, Bayesian
// optimisation and Hyperband) where a candidate's shape is a newly compiled network: each shape
// is written as a header, compiled into a trial trainer (cacc-trial) with the project's own flags
// and cached by hash; run-time hyper-parameters are flags of the trial; trials are processes.
//   cacc-tune --dataset DIR --optimiser random|bayesian|hyperband --max-trials N --max-epochs E
// docs/tuning.md describes the work directory, trials.jsonl and the report. The search is
// cacc/tune/search.hpp; where trials run, tune/local_executor.hpp and tune/mpi.hpp.
#include "cacc/data/thesis_dataset.hpp"
#include "cacc/io/hdf5.hpp"
#include "cacc/tune/hyperband.hpp"
#include "cacc/tune/search.hpp"
#include "common/flags.hpp"
#include "common/tune_report.hpp"
#include "tune/candidates.hpp"
#include "tune/check_flags.hpp"
#include "tune/local_executor.hpp"
#include "tune/process.hpp"
#ifdef CACC_WITH_MPI
#include "tune/mpi.hpp"
#endif

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include <unistd.h>

#include <csignal>
#include <cstdio>
#include <filesystem>
#include <iostream>

using namespace cacc;
using nlohmann::json;
namespace fs = std::filesystem;

namespace {

volatile std::sig_atomic_t interrupted = 0;
extern "C" void on_signal(int) { interrupted = 1; }

using Options = tune::SearchOptions;

int classes_of(const std::string& dataset) {
  if (fs::is_directory(dataset)) return int(data::read_labels(dataset).size());
  h5::File f = h5::File::open(dataset);
  return int(h5::read_string_attrs(f.id(), "classes", dataset).size());
}

/// The best trial's header (its trainer's --export-header) and best.json, which --train pred
/// runs: the best model with its own trial trainer.
void export_best(const Options& o, tune::SearchResult& r) {
  const fs::path work = fs::absolute(o.work_dir).lexically_normal();
  const tune::Candidate& c = *r.best_candidate;
  std::vector<std::string> a = {c.binary};
  a.insert(a.end(), c.extra.begin(), c.extra.end());
  const fs::path hpp = fs::path(r.summary.best_model).replace_extension(".hpp");
  a.insert(a.end(), {"--model", r.summary.best_model, "--export-header", hpp.string(),
                     "--namespace", "tuned_model"});
  const fs::path log = work / "export.log";
  if (tune::run_and_wait(a, log) != 0)
    throw Error("exporting the best model failed: " + tune::tail_of(log));
  r.summary.best_header = hpp.string();
  const json best = {
      {"trial_id", r.best->id},        {"config", r.best->config}, {"objective", r.best->objective},
      {"model", r.summary.best_model}, {"binary", c.binary},       {"arguments", c.extra}};
  io::write_text_atomically((work / "best.json").string(),
                            [&](std::ostream& os) { os << best.dump(1) << "\n"; });
}

int tune_main(Options& o, tune::Executor* executor);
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
  return tune_main(o, nullptr);
}

namespace {

int tune_main(Options& o, tune::Executor* executor) {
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
        b = json::parse(tune::read_text(bj));
      } catch (const json::exception&) {
        throw Error(bj.string() + ": corrupt (not JSON)");
      }
      std::vector<std::string> a = {b.at("binary").get<std::string>()};
      const fs::path work = fs::absolute(o.work_dir).lexically_normal();
      std::vector<fs::path> roots = {work / "cache", bin_dir};
      if (!o.cache_dir.empty()) roots.push_back(fs::absolute(o.cache_dir));
      tune::check_trusted_executable(a[0], roots, bj.string());
      // a candidate's trainer (not cacc-train, the fixed net's): byte for byte the one built
      if (fs::canonical(a[0]).parent_path() != bin_dir) tune::check_built_digest(a[0], bj.string());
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
    const std::string space_text = tune::read_text(o.space_path);
    tune::Space space = tune::Space::load(o.space_path);
    tune::narrow_space(o, space);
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
    tune::check_trial_flags(bin_dir / "cacc-train", space, o.space_path, o.dataset, o.trial_args,
                            o.objective_flags());
    std::signal(SIGINT, on_signal);
    std::signal(SIGTERM, on_signal);
    tune::CandidateCache candidates(o, space, std::move(tc), bin_dir, classes);
    std::optional<tune::LocalExecutor> local;
    if (!executor) executor = &local.emplace(o.jobs);
    tune::Search search(o, space, space_text, candidates, *executor, &interrupted);
    tune::SearchResult r = search.run();
    if (r.interrupted) {
      std::fprintf(stderr, "cacc-tune: interrupted; `--resume` continues from %s\n",
                   (fs::path(o.work_dir) / "trials.jsonl").c_str());
      return 130;
    }
    if (r.best) export_best(o, r);
    apps::write_tune_report(o.work_dir, r.summary);
    std::printf("%s", apps::tune_summary_text(r.summary).c_str());
    if (!r.best) {
      std::fprintf(stderr, "cacc-tune: error: no trial completed (see %s)\n",
                   (fs::path(o.work_dir) / "trials.jsonl").c_str());
      return 1;
    }
    return 0;
  } catch (const std::exception& e) {
    std::cerr << "cacc-tune: error: " << cacc::cli::what(e) << "\n";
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
  bool lost = false;
  if (rank > 0) {
    rc = tune::mpi::Worker(rank, o.worker_timeout, std::max(1, local - leaders)).run();
  } else if (size < 2) {
    std::cerr << "cacc-tune: error: --backend mpi needs at least 2 ranks (mpirun -np N, N >= 2: "
                 "rank 0 searches, the others train)\n";
    rc = 1;
  } else {
    tune::mpi::Leader leader(size - 1, o.worker_timeout);
    rc = tune_main(o, &leader);
    leader.interrupt(); // the ranks still there stop (all of them after an error before the search)
    lost = leader.lost_any();
  }
  std::fflush(stdout);
  std::fflush(stderr);
  // a lost worker never reaches MPI_Finalize; waiting for it would hang
  if (lost) _exit(rc);
  MPI_Finalize();
  return rc;
}
#endif

} // namespace
