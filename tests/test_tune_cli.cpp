// cacc-tune end to end on a tiny dataset: a candidate compiled once and cached, trials recorded in
// trials.jsonl, the report and the best model with its header, --resume without repeating
// trials, and the failures it must report clearly.
#define BOOST_TEST_MODULE tune_cli
#include "cacc/data/tensor_dataset.hpp"
#include "cacc/io/model_file.hpp"
#include "cli_common.hpp"
#include "tb_reader.hpp"
#include "tune_fixture.hpp"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <fstream>
#include <map>
#include <set>

using namespace cacc;
using namespace cacc::test;
namespace fs = std::filesystem;

namespace {

std::vector<nlohmann::json> trial_log(const std::string& path) {
  std::vector<nlohmann::json> v;
  std::ifstream is(path);
  for (std::string l; std::getline(is, l);) v.push_back(nlohmann::json::parse(l));
  return v;
}

std::size_t count(const std::string& s, const std::string& what) {
  std::size_t n = 0;
  for (auto at = s.find(what); at != std::string::npos; at = s.find(what, at + 1)) ++n;
  return n;
}

struct Setup {
  TempDir d;
  std::string tune;
  Setup() {
    make_tune_dataset(d);
    write_tune_space(d, "[0.01, 0.001]");
    tune = "cacc-tune --dataset " + d / "ds.h5" + " --space " + d / "space.json" + " --threads 1 ";
  }
};

} // namespace

BOOST_AUTO_TEST_SUITE(cacc_tune)

BOOST_AUTO_TEST_CASE(compiles_once_records_reports_and_resumes) {
  Setup s;
  const std::string w = s.d / "w";
  auto r = run(s.tune + "--max-epochs 1 --optimiser random --max-trials 2 --work-dir " + w);
  BOOST_TEST_REQUIRE(r.status == 0, r.output);
  BOOST_TEST(count(r.output, "[compile] ") == 2u, r.output); // started, ready: one candidate
  const auto log = trial_log(w + "/trials.jsonl");
  BOOST_TEST_REQUIRE(log.size() == 4u); // running and completed, per trial
  double best = -1;
  std::set<double> rates;
  for (const auto& j : log) {
    BOOST_TEST(j["hash"] == log[0]["hash"]);
    for (const char* k : {"trial_id", "config", "hash", "status", "compile_seconds"})
      BOOST_TEST(j.contains(k), k << " not in " << j.dump());
    if (j["status"] == "completed") {
      BOOST_TEST(j.contains("latency_us"), j.dump()); // measured before it trained
      BOOST_TEST(j["metrics"]["epochs"].size() == 1u);
      BOOST_TEST(j["objective"] == j["metrics"]["val_accuracy"]);
      BOOST_TEST(j.contains("train_seconds"));
      // the trainer's peak resident memory (wait4), above its estimate of the buffers alone
      BOOST_TEST(j.value("peak_rss_mb", 0.0) > j["metrics"].value("memory_estimate_mb", 1e9),
                 j.dump());
      best = std::max(best, j["objective"].get<double>());
      rates.insert(j["config"]["learning_rate"].get<double>());
    }
  }
  BOOST_TEST(rates.size() == 2u); // two distinct configurations
  char want[64];
  std::snprintf(want, sizeof want, "val_accuracy=%.4f", best);
  BOOST_TEST(r.output.find(std::string("best trial=")) != std::string::npos);
  BOOST_TEST(r.output.find(want) != std::string::npos, want << " not in\n" << r.output);
  for (const char* f : {"report.txt", "report.png", "best.h5", "best.hpp", "search.json"})
    BOOST_TEST(fs::exists(w + "/" + f), f);
  std::ifstream hpp(w + "/best.hpp");
  const std::string header((std::istreambuf_iterator<char>(hpp)), {});
  BOOST_TEST(header.find("using Net = cacc::models::ThesisFamily<4, 4, 4, 8, 3>;") !=
             std::string::npos);
  BOOST_TEST(io::read_model_info(w + "/best.h5").topology.find("conv2d(4,5,relu)") !=
             std::string::npos);

  // TensorBoard: each trial's train/validation runs, its hyper-parameters and objective, and the
  // search's progress, all equal to the trial log.
  for (const auto& j : log) {
    if (j["status"] != "completed") continue;
    const fs::path t = fs::path(w) / "trials" / std::to_string(j["trial_id"].get<int>());
    BOOST_TEST(read_run(t / "train").size() == 4u); // version, loss, accuracy, learning rate
    // version, loss, accuracy and each class's recall (the three of the thesis data)
    const auto val = read_run(t / "validation");
    BOOST_TEST(val.size() == 6u);
    BOOST_TEST(std::count_if(val.begin(), val.end(),
                             [](const auto& e) { return e.tag == "epoch_recall_collision"; }) == 1);
    std::map<std::string, float> hp;
    for (const auto& e : read_run(t / "hparams")) hp[e.tag] = e.value;
    BOOST_TEST(hp.at("hp/learning_rate") == float(j["config"]["learning_rate"].get<double>()));
    BOOST_TEST(hp.at("objective/val_accuracy") == float(j["objective"].get<double>()));
    // the HParams tab's session of the trial: its start and its successful end
    const auto session = plugin_summaries(event_file(t));
    BOOST_TEST(session.size() == 2u);
    for (const char* tag : {"_hparams_/session_start_info", "_hparams_/session_end_info"})
      BOOST_TEST((session.count(tag) && session.at(tag).first == "hparams"), tag);
    const auto end =
        fields(fields(session.at("_hparams_/session_end_info").second).find(4)->second);
    BOOST_TEST(end.find(1)->second == std::string(1, '\x01')); // STATUS_SUCCESS
  }
  // ... and its experiment, once, at the top of the work dir (docs/logging.md)
  const auto experiment = plugin_summaries(event_file(w));
  BOOST_TEST(experiment.size() == 1u);
  BOOST_TEST(experiment.count("_hparams_/experiment") == 1u);
  std::size_t search_objectives = 0;
  for (const auto& e : read_run(fs::path(w) / "search"))
    search_objectives += e.tag == "objective/val_accuracy";
  BOOST_TEST(search_objectives == 2u);

  // --resume: nothing to run again, nothing to compile, nothing appended.
  r = run(s.tune + "--max-epochs 1 --optimiser random --max-trials 2 --resume --work-dir " + w);
  BOOST_TEST_REQUIRE(r.status == 0, r.output);
  BOOST_TEST(count(r.output, "on record (") == 2u, r.output);
  BOOST_TEST(count(r.output, "[compile]") == 0u, r.output);
  BOOST_TEST(trial_log(w + "/trials.jsonl").size() == 4u);
  BOOST_TEST(plugin_summaries(event_file(w)).size() == 1u); // the experiment is not written twice
  { // the resumed run's report counts the whole search's time (it counted only its own)
    std::ifstream rep(w + "/report.txt");
    const std::string text((std::istreambuf_iterator<char>(rep)), {});
    auto value = [&](const std::string& key) {
      return std::stod(text.substr(text.find(key + "=") + key.size() + 1));
    };
    double train = 0, elapsed = 0;
    for (const auto& j : trial_log(w + "/trials.jsonl"))
      train += j.value("train_seconds", 0.0),
          elapsed = std::max(elapsed, j.value("elapsed_seconds", 0.0));
    BOOST_TEST(train > 0.0);
    BOOST_TEST(std::abs(value("train_seconds") - train) < 0.1, text);
    BOOST_TEST(value("wall_seconds") >= elapsed - 0.05, text);
    BOOST_TEST(value("compile_seconds") > 0.0, text);
  }

  // --train pred: the best model classifies a split by its own trial trainer; the summary's
  // accuracy is the CSV's.
  r = run(s.tune + "--train pred --split Train --work-dir " + w);
  BOOST_TEST_REQUIRE(r.status == 0, r.output);
  std::ifstream csv(w + "/predictions/predictions.csv");
  std::string line;
  std::getline(csv, line);
  BOOST_TEST(line == "index;class_id;label;p0;p1;p2;true_class_id");
  std::size_t n = 0, ok = 0;
  while (std::getline(csv, line)) {
    const auto a = line.find(';'), b = line.find(';', a + 1);
    ok += line.substr(a + 1, b - a - 1) == line.substr(line.rfind(';') + 1), ++n;
  }
  const std::size_t train = data::read_tensor_dataset(s.d / "ds.h5").select(0).y.size();
  BOOST_TEST(n == train);
  std::ifstream sum(w + "/predictions/summary.txt");
  const std::string summary((std::istreambuf_iterator<char>(sum)), {});
  BOOST_TEST(summary.find("samples=" + std::to_string(train) + "\n") != std::string::npos, summary);
  BOOST_TEST(std::abs(std::stod(summary.substr(summary.find("accuracy=") + 9)) -
                      double(ok) / double(n)) < 1e-5);

  // A best.json that names another program (anyone who can write the work dir could): refused
  // before anything runs.
  {
    const std::string bj = test::read_text(w + "/best.json");
    auto j = nlohmann::json::parse(bj);
    j["binary"] = "/bin/sh";
    std::ofstream(w + "/best.json") << j.dump();
    r = run(s.tune + "--train pred --split Train --work-dir " + w);
    BOOST_TEST(r.status == 1, r.output);
    BOOST_TEST(r.output.find("is not a trial trainer of this cacc-tune") != std::string::npos,
               r.output);
    std::ofstream(w + "/best.json") << bj;
  }

  // The same work dir for another search, or again without --resume: refused.
  r = run(s.tune + "--optimiser random --max-trials 2 --max-epochs 2 --resume --work-dir " + w);
  BOOST_TEST(r.status == 1);
  BOOST_TEST(r.output.find("holds a different search (max_epochs") != std::string::npos, r.output);
  r = run(s.tune + "--max-epochs 1 --optimiser random --max-trials 2 --work-dir " + w);
  BOOST_TEST(r.status == 1);
  BOOST_TEST(r.output.find("--resume continues it") != std::string::npos, r.output);
  // A work dir that lost search.json, and one whose trials.jsonl is corrupt before its last line:
  // refused, instead of rerunning trials under their old ids or skipping the bad one.
  const std::string lost = s.d / "lost", corrupt = s.d / "corrupt";
  for (const std::string& c : {lost, corrupt}) {
    fs::create_directories(c);
    fs::copy(w + "/trials.jsonl", c + "/trials.jsonl");
  }
  fs::copy_file(w + "/search.json", corrupt + "/search.json");
  {
    const auto lines = trial_log(w + "/trials.jsonl");
    std::ofstream os(corrupt + "/trials.jsonl");
    os << lines[0].dump() << "\n{\"trial_id\": 1, \"conf\n" << lines[1].dump() << "\n";
  }
  r = run(s.tune + "--max-epochs 1 --optimiser random --max-trials 2 --resume --work-dir " + lost);
  BOOST_TEST(r.status == 1);
  BOOST_TEST(r.output.find("search.json is missing") != std::string::npos, r.output);
  r = run(s.tune + "--max-epochs 1 --optimiser random --max-trials 2 --resume --work-dir " +
          corrupt);
  BOOST_TEST(r.status == 1);
  BOOST_TEST(r.output.find("trials.jsonl: line 2 is corrupt") != std::string::npos, r.output);

  // Another search over the same cache: the candidate is not compiled again. A budget no
  // candidate meets rejects them all and says so.
  r = run(
      s.tune +
      "--max-epochs 1 --optimiser random --max-trials 1 --latency-budget-us 0.001 --cache-dir " +
      w + "/cache --work-dir " + s.d / "w2");
  BOOST_TEST(r.status == 1);
  BOOST_TEST(count(r.output, "[compile]") == 0u, r.output);
  BOOST_TEST(r.output.find("rejected (latency") != std::string::npos, r.output);
  BOOST_TEST(r.output.find("cacc-tune: error: no trial completed") != std::string::npos, r.output);
  const auto rejected = trial_log(s.d / "w2/trials.jsonl");
  // one line: a rejected shape rules out every configuration of it
  BOOST_TEST_REQUIRE(rejected.size() == 1u);
  BOOST_TEST(rejected[0]["status"] == "rejected");

  // Each built trainer's SHA-256 is recorded beside it, as sha256sum computes it; a trainer
  // changed since (one byte appended, still a program of this user) is refused before it runs.
  {
    std::string binary;
    for (const auto& e : fs::directory_iterator(w + "/cache"))
      if (fs::exists(e.path() / "cacc-trial")) binary = (e.path() / "cacc-trial").string();
    BOOST_TEST_REQUIRE(!binary.empty());
    const auto sum = run("sh -c 'sha256sum " + binary + "'");
    BOOST_TEST_REQUIRE(sum.status == 0, sum.output);
    const std::string recorded = test::read_text(binary + ".sha256");
    BOOST_TEST(recorded.substr(0, 64) == sum.output.substr(0, 64));
    BOOST_TEST(recorded.size() > 64u);
    fs::copy_file(binary, binary + ".orig");
    std::ofstream(binary, std::ios::app) << '\0';
    r = run(s.tune + "--max-epochs 1 --optimiser random --max-trials 1 --cache-dir " + w +
            "/cache --work-dir " + s.d / "w6");
    BOOST_TEST(r.status == 1, r.output);
    BOOST_TEST(r.output.find(" changed since it was built (its SHA-256 is not the one in ") !=
                   std::string::npos,
               r.output);
    BOOST_TEST(r.output.find("[trial") == std::string::npos, r.output); // nothing ran
    fs::rename(binary + ".orig", binary);
  }

  // A flag the trainer does not know: refused before the search starts (every trial failed on
  // it, each after a compile).
  r = run(s.tune + "--max-epochs 1 --max-trials 2 --trial-args=--no-such-flag --cache-dir " + w +
          "/cache --work-dir " + s.d / "w3");
  BOOST_TEST(r.status == 1);
  BOOST_TEST(lines(r.output) == 1u, r.output);
  BOOST_TEST(r.output.find("--trial-args '--no-such-flag': ") != std::string::npos, r.output);
  BOOST_TEST(!fs::exists(s.d / "w3"));
  // A trial that fails (more folds than the data has groups, found once it is read) is recorded
  // as failed and the search goes on to the next.
  r = run(s.tune + "--max-epochs 1 --optimiser random --max-trials 2 --trial-args='--kfold 100' " +
          "--cache-dir " + w + "/cache --work-dir " + s.d / "w3");
  BOOST_TEST(r.status == 1);
  const auto failed = trial_log(s.d / "w3/trials.jsonl");
  BOOST_TEST_REQUIRE(failed.size() == 4u);
  BOOST_TEST(failed[1]["status"] == "failed");
  BOOST_TEST(failed[3]["status"] == "failed");
  BOOST_TEST(failed[1]["error"].get<std::string>().find("--kfold 100") != std::string::npos,
             failed[1].dump());

  // --objective leave_pair_out: a trial's objective is its leave-pair-out pooled accuracy.
  r = run(s.tune + "--max-epochs 1 --optimiser random --max-trials 1 --objective leave_pair_out " +
          "--cache-dir " + w + "/cache --work-dir " + s.d / "w5");
  BOOST_TEST_REQUIRE(r.status == 0, r.output);
  const auto lpo = trial_log(s.d / "w5/trials.jsonl");
  BOOST_TEST_REQUIRE(lpo.size() == 2u);
  BOOST_TEST(lpo[1]["status"] == "completed");
  BOOST_TEST(lpo[1]["objective"] == lpo[1]["metrics"]["leave_pair_out"]["pooled"]);
  BOOST_TEST(lpo[1]["metrics"]["leave_pair_out"]["pairs"].size() >= 2u);

  // --trial-timeout: a trial that trains too long is killed and failed; with --retries, run
  // again first (a `retrying` line, not a finished trial).
  r = run(s.tune + "--max-epochs 100000 --optimiser random --max-trials 1 --trial-timeout 2 " +
          "--retries 1 --cache-dir " + w + "/cache --work-dir " + s.d / "w4");
  BOOST_TEST(r.status == 1, r.output);
  const auto timed = trial_log(s.d / "w4/trials.jsonl");
  BOOST_TEST_REQUIRE(timed.size() == 4u); // running, retrying, running, failed
  BOOST_TEST(timed[1]["status"] == "retrying");
  BOOST_TEST(timed[3]["status"] == "failed");
  BOOST_TEST(timed[3]["error"].get<std::string>().find("timed out after 2 s") != std::string::npos,
             timed[3].dump());
  BOOST_TEST(timed[3]["train_seconds"].get<double>() < 30.0);

  // Bayesian optimisation: 2 random points, then the GP's choice, all distinct.
  std::ofstream(s.d / "space3.json") << R"({"parameters": [
      {"name": "filters", "role": "shape", "values": [4], "default": 4},
      {"name": "units", "role": "shape", "values": [8], "default": 8},
      {"name": "learning_rate", "flag": "--learning-rate", "values": [0.1, 0.01, 0.001],
       "default": 0.001}]})";
  const std::string tune3 = "cacc-tune --dataset " + s.d / "ds.h5" + " --space " +
                            s.d / "space3.json" + " --threads 1 --cache-dir " + w + "/cache ";
  r = run(tune3 +
          "--optimiser bayesian --initial-points 2 --max-trials 3 --max-epochs 1 "
          "--work-dir " +
          s.d / "bo");
  BOOST_TEST_REQUIRE(r.status == 0, r.output);
  std::set<double> bo_rates;
  for (const auto& j : trial_log(s.d / "bo/trials.jsonl"))
    if (j["status"] == "completed") bo_rates.insert(j["config"]["learning_rate"].get<double>());
  BOOST_TEST(bo_rates.size() == 3u, r.output);

  // Hyperband, R = 3, eta = 3: bracket 1 wants 3 configurations at 1 epoch (the space has 3),
  // its best goes on to 3 epochs from its checkpoint; bracket 0 trains 2 for 3 epochs.
  r = run(tune3 + "--optimiser hyperband --max-epochs 3 --factor 3 --work-dir " + s.d / "hb");
  BOOST_TEST_REQUIRE(r.status == 0, r.output);
  std::map<int, nlohmann::json> done;
  for (const auto& j : trial_log(s.d / "hb/trials.jsonl"))
    if (j["status"] == "completed") done[j["trial_id"].get<int>()] = j;
  BOOST_TEST_REQUIRE(done.size() == 6u, r.output);
  int continued = 0;
  for (const auto& [id, j] : done) {
    if (j["bracket"] == 1 && j["round"] == 0) BOOST_TEST(j["metrics"]["epochs"].size() == 1u);
    if (j["bracket"] == 0) BOOST_TEST(j["metrics"]["epochs"].size() == 3u);
    if (j["bracket"] == 1 && j["round"] == 1) {
      ++continued;
      const auto& parent = done.at(j["parent"].get<int>());
      BOOST_TEST(parent["config"] == j["config"]);
      for (const auto& [id2, k] : done) // the best of its round
        if (k["bracket"] == 1 && k["round"] == 0)
          BOOST_TEST(parent["objective"].get<double>() >= k["objective"].get<double>());
      // the epochs of round 0 come from the checkpoint; two more were trained
      const auto& e = j["metrics"]["epochs"];
      BOOST_TEST_REQUIRE(e.size() == 3u);
      BOOST_TEST(e[0]["loss"] == parent["metrics"]["epochs"][0]["loss"]);
    }
  }
  BOOST_TEST(continued == 1);
}

// family is a shape parameter: a thesis-format directory feeds the 2-D net its images and the 1-D
// net its profiles, so one search compares both.
BOOST_AUTO_TEST_CASE(searches_both_families_on_a_thesis_format_dataset) {
  TempDir d;
  make_tune_dataset(d);
  BOOST_TEST_REQUIRE(run("cacc-dataset --logs " + d / "s1.h5" + " " + d / "s2.h5" +
                         " --joints 2 --stride 20 --max-per-class 40 --test-fraction 0 --out " +
                         d / "img")
                         .status == 0);
  std::ofstream(d / "space.json") << R"({"parameters": [
      {"name": "family", "role": "shape", "values": ["thesis", "profile"], "default": "profile"},
      {"name": "filters", "role": "shape", "values": [4], "default": 4},
      {"name": "units", "role": "shape", "values": [8], "default": 8}]})";
  const std::string w = d / "w";
  const auto r =
      run("cacc-tune --dataset " + d / "img" + " --space " + d / "space.json" +
          " --threads 1 --max-epochs 1 --optimiser random --max-trials 2 --work-dir " + w);
  BOOST_TEST_REQUIRE(r.status == 0, r.output);
  std::map<std::string, nlohmann::json> done;
  for (const auto& j : trial_log(w + "/trials.jsonl"))
    if (j["status"] == "completed") done[j["config"]["family"].get<std::string>()] = j;
  BOOST_TEST_REQUIRE(done.size() == 2u, r.output);
  BOOST_TEST(r.output.find("ThesisFamily<4, 4, 4, 8, 3>") != std::string::npos, r.output);
  BOOST_TEST(r.output.find("ProfileFamily<cacc::models::profile_bins, 2, 2, 4, 8, 3>") !=
                 std::string::npos,
             r.output);
  // The profile net is two orders of magnitude cheaper to run.
  BOOST_TEST(done["profile"]["latency_us"].get<double>() * 20 <
             done["thesis"]["latency_us"].get<double>());
  const auto bad = run("cacc-tune --dataset " + d / "img" + " --space " + d / "bad.json" +
                       " --max-trials 1 --work-dir " + d / "w2");
  BOOST_TEST(bad.status != 0);
  std::ofstream(d / "bad.json") << R"({"parameters": [
      {"name": "family", "role": "shape", "values": ["thesis", "resnet"], "default": "thesis"}]})";
  const auto bad2 = run("cacc-tune --dataset " + d / "img" + " --space " + d / "bad.json" +
                        " --max-trials 1 --work-dir " + d / "w3");
  BOOST_TEST(bad2.status != 0);
  BOOST_TEST(bad2.output.find("\"resnet\" is not a family") != std::string::npos, bad2.output);
}

BOOST_AUTO_TEST_CASE(compile_errors_name_the_candidate) {
  Setup s;
  // A toolchain whose compile line cannot work.
  std::ifstream is(std::string(CACC_BIN_DIR) + "/../share/cacc/tune/toolchain.txt");
  std::string tc((std::istreambuf_iterator<char>(is)), {});
  tc.replace(tc.find("[compile]\n"), 10, "[compile]\n--no-such-compiler-flag\n");
  std::ofstream(s.d / "toolchain.txt") << tc;
  const auto r =
      run("sh -c 'CACC_TUNE_TOOLCHAIN=" + s.d / "toolchain.txt" + " " + CACC_BIN_DIR + "/" +
          s.tune + "--max-epochs 1 --max-trials 1 --work-dir " + s.d / "w" + " 2>&1'");
  BOOST_TEST(r.status == 1);
  BOOST_TEST(r.output.find("compile of cacc::models::ThesisFamily<4, 4, 4, 8, 3> failed") !=
                 std::string::npos,
             r.output);
  BOOST_TEST(r.output.find("no-such-compiler-flag") != std::string::npos, r.output);
}

BOOST_AUTO_TEST_CASE(hyperband_schedule_and_bad_input) {
  const auto r = run("cacc-tune --optimiser hyperband --max-epochs 81 --factor 3 --dry-run");
  BOOST_TEST_REQUIRE(r.status == 0, r.output);
  BOOST_TEST(lines(r.output) == 15u);
  BOOST_TEST(r.output.rfind("bracket=4 round=0 configs=81 epochs=1\n", 0) == 0u);
  BOOST_TEST(r.output.find("\nbracket=3 round=0 configs=34 epochs=3\n") != std::string::npos);
  BOOST_TEST(r.output.find("\nbracket=0 round=0 configs=5 epochs=81\n") != std::string::npos);

  TempDir d;
  // The thesis's modes over its space (apps/tune/thesis-space.json): 1800 configurations;
  // --train one: the fixed net's 4 learning rates; none: the fixed net once.
  for (const auto& [mode, want] :
       {std::pair{"all", "configurations=1800 "}, std::pair{"one", "configurations=4 "},
        std::pair{"none", "configurations=1 "}}) {
    const auto m = run("cacc-tune --dataset " + d / "" + " --train " + mode + " --dry-run");
    BOOST_TEST(m.status == 0, m.output);
    BOOST_TEST(m.output.find(want) != std::string::npos, mode << ": " << m.output);
  }
  std::ofstream(d / "empty.json") << R"({"parameters": []})";
  auto b = run("cacc-tune --dataset " + d / "empty.json" + " --space " + d / "empty.json");
  BOOST_TEST(b.status == 1);
  BOOST_TEST(b.output ==
             "cacc-tune: error: " + d / "empty.json" + ": the search space has no parameters\n");
  b = run("cacc-tune --dataset /nonexistent");
  BOOST_TEST(b.status == 1);
  BOOST_TEST(b.output.find("no such dataset") != std::string::npos);
  b = run("cacc-tune --optimiser grid");
  BOOST_TEST(b.status != 0);
  // A value the trainer refuses: found before anything compiles (every trial failed, each
  // after a compile).
  Setup s;
  write_tune_space(s.d, "[0.001, -1]");
  b = run(s.tune + "--max-trials 2 --work-dir " + s.d / "w");
  BOOST_TEST(b.status == 1);
  BOOST_TEST(lines(b.output) == 1u, b.output);
  BOOST_TEST(b.output.find("space.json: parameter learning_rate = -1 (--learning-rate): "
                           "cacc-train: error: --learning-rate: -1 is not > 0") !=
                 std::string::npos,
             b.output);
  BOOST_TEST(!fs::exists(s.d / "w"));
}

BOOST_AUTO_TEST_SUITE_END()
