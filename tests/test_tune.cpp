// The tuning library: Hyperband's schedule against the paper's table, the search space file, the
// Gaussian process against scikit-learn, the acquisitions against hand-computed values, the trial
// log's lines and resume rules against hand-written logs, the toolchain file and its precompiled
// header's staleness against files with set times, the proposers against hand-made trial lists.
#define BOOST_TEST_MODULE tune
#include "cacc/codegen/candidate_header.hpp"
#include "cacc/train/memory.hpp"
#include "cacc/tune/candidate.hpp"
#include "cacc/tune/gp.hpp"
#include "cacc/tune/hyperband.hpp"
#include "cacc/tune/proposer.hpp"
#include "cacc/tune/search.hpp"
#include "cacc/tune/space.hpp"
#include "cacc/tune/toolchain.hpp"
#include "cacc/tune/trial.hpp"

#include "common/files.hpp"
#include "error_of.hpp"

#include <boost/test/unit_test.hpp>

#include <chrono>
#include <csignal>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <set>
#include <unistd.h>

using namespace cacc;
using namespace cacc::tune;

namespace {
using test::error_of;
nlohmann::json fixture(const std::string& f) {
  std::ifstream is(std::string(CACC_REFERENCE_DIR) + "/" + f);
  return nlohmann::json::parse(is);
}
} // namespace

BOOST_AUTO_TEST_SUITE(hyperband)

// Li et al. (JMLR 2018), Table 1: R = 81, eta = 3, (n_i, r_i) per bracket s and round i.
BOOST_AUTO_TEST_CASE(schedule_equals_the_papers_table) {
  const int table[5][5][2] = {
      {{81, 1}, {27, 3}, {9, 9}, {3, 27}, {1, 81}}, // s = 4
      {{34, 3}, {11, 9}, {3, 27}, {1, 81}},         // s = 3
      {{15, 9}, {5, 27}, {1, 81}},                  // s = 2
      {{8, 27}, {2, 81}},                           // s = 1
      {{5, 81}},                                    // s = 0
  };
  const auto rounds = hyperband_schedule(81, 3);
  BOOST_TEST_REQUIRE(rounds.size() == 15u);
  std::size_t k = 0;
  for (int s = 4; s >= 0; --s)
    for (int i = 0; i <= s; ++i, ++k) {
      BOOST_TEST(rounds[k].bracket == s);
      BOOST_TEST(rounds[k].round == i);
      BOOST_TEST(rounds[k].configs == table[4 - s][i][0], "s=" << s << " i=" << i);
      BOOST_TEST(rounds[k].epochs == table[4 - s][i][1], "s=" << s << " i=" << i);
    }
}

BOOST_AUTO_TEST_CASE(small_budgets_and_bad_arguments) {
  // R = 9, eta = 3: s_max = 2, B = 27: (9,1)(3,3)(1,9) / (5,3)(1,9) -> n = ceil(27/9*3/2) = 5 /
  // (3,9)
  const auto r = hyperband_schedule(9, 3);
  const int want[][4] = {{2, 0, 9, 1}, {2, 1, 3, 3}, {2, 2, 1, 9},
                         {1, 0, 5, 3}, {1, 1, 1, 9}, {0, 0, 3, 9}};
  BOOST_TEST_REQUIRE(r.size() == 6u);
  for (std::size_t k = 0; k < 6; ++k) {
    BOOST_TEST(r[k].bracket == want[k][0]);
    BOOST_TEST(r[k].round == want[k][1]);
    BOOST_TEST(r[k].configs == want[k][2]);
    BOOST_TEST(r[k].epochs == want[k][3]);
  }
  BOOST_TEST(hyperband_schedule(1, 3).size() == 1u); // s_max = 0: one bracket of one round
  BOOST_CHECK_THROW(hyperband_schedule(0, 3), Error);
  BOOST_CHECK_THROW(hyperband_schedule(27, 1), Error);
}

BOOST_AUTO_TEST_SUITE_END()

BOOST_AUTO_TEST_SUITE(space)

const char* thesis_space = R"({"parameters": [
  {"name": "filters", "role": "shape", "values": [32, 64, 128, 256, 512], "default": 32},
  {"name": "units", "role": "shape", "values": [32, 64, 128, 256, 512], "default": 128},
  {"name": "dropout", "flag": "--dropout", "values": [0.1, 0.2, 0.3, 0.4, 0.5, 0.6], "default": 0.3},
  {"name": "learning_rate", "flag": "--learning-rate", "values": [0.1, 0.01, 0.001, 0.0001],
   "default": 0.001},
  {"name": "optimiser", "flag": "--inner-optimiser", "values": ["adam", "sgd", "rms"],
   "default": "adam"}]})";

BOOST_AUTO_TEST_CASE(enumerates_encodes_and_restricts) {
  Space s = Space::parse(nlohmann::json::parse(thesis_space), "space.json");
  BOOST_TEST(s.size() == 5u * 5 * 6 * 4 * 3);
  std::set<std::string> seen;
  for (std::size_t k = 0; k < s.size(); ++k) {
    const Config c = s.at(k);
    BOOST_TEST_REQUIRE(s.index(c) == k);
    seen.insert(c.dump());
  }
  BOOST_TEST(seen.size() == s.size()); // all distinct
  const Config d = s.defaults();
  BOOST_TEST(d["filters"] == 32);
  BOOST_TEST(d["optimiser"] == "adam");
  // rank-scaled numbers (learning rate 1e-3 is rank 1 of 4 ascending: 1/3), one-hot strings
  const auto x = s.encode(d);
  const std::vector<double> want = {0.0, 0.5, 0.4, 1.0 / 3.0, 1, 0, 0};
  BOOST_TEST_REQUIRE(x.size() == want.size());
  for (std::size_t k = 0; k < x.size(); ++k) BOOST_TEST(std::abs(x[k] - want[k]) < 1e-12);
  BOOST_TEST(s.shape_of(d).dump() == R"({"filters":32,"units":128})");

  s.search_only({"learning_rate"}); // --train one
  BOOST_TEST(s.size() == 4u);
  BOOST_TEST(s.encode(s.at(2)).size() == 1u);
  s.fix("learning_rate", 0.01);
  BOOST_TEST(s.size() == 1u);
  BOOST_TEST(s.defaults()["learning_rate"] == 0.01);
  BOOST_CHECK_THROW(s.fix("learning_rate", 0.5), Error);
}

BOOST_AUTO_TEST_CASE(bad_spaces_say_what_is_wrong) {
  const std::pair<const char*, const char*> cases[] = {
      {R"({"parameters": []})", "no parameters"},
      {R"({"params": []})", "\"parameters\" array"},
      {R"({"parameters": [{"name": "units", "role": "shape", "values": [], "default": 1}]})",
       "units has no values"},
      {R"({"parameters": [{"name": "units", "role": "shape", "values": [8], "default": 16}]})",
       "default 16 is not one of its values"},
      {R"({"parameters": [{"name": "kernel", "role": "shape", "values": [3], "default": 3}]})",
       "not one cacc-tune can compile"},
      {R"({"parameters": [{"name": "units", "role": "shape", "values": [0.5], "default": 0.5}]})",
       "not a size"},
      {R"({"parameters": [{"name": "dropout", "values": [0.1], "default": 0.1}]})",
       "needs the trial's \"flag\""},
      {R"({"parameters": [{"name": "a", "flag": "--a", "values": [1, "x"], "default": 1}]})",
       "mixes numbers and strings"},
      {R"({"parameters": [{"name": "a", "flag": "--a", "values": [1], "default": 1},
                          {"name": "a", "flag": "--a", "values": [2], "default": 2}]})",
       "appears twice"},
  };
  for (const auto& [text, message] : cases) {
    const std::string e =
        error_of([&] { Space::parse(nlohmann::json::parse(text), "space.json"); });
    BOOST_TEST(e.find(message) != std::string::npos, text << " -> " << e);
    BOOST_TEST(e.rfind("space.json: ", 0) == 0u);
  }
  BOOST_TEST(error_of([] { Space::load("/nonexistent/space.json"); }).find("cannot open") !=
             std::string::npos);
}

BOOST_AUTO_TEST_SUITE_END()

BOOST_AUTO_TEST_SUITE(candidate)

// The shapes a search compiles, as the C++ types of cacc/models/ (written out by hand here):
// each family's defaults are its fixed net, ThesisNet = ThesisFamily<32, 64, 128, 128, 3> and
// ProfileNet = ProfileFamily<profile_bins, 2, 16, 32, 32, 3>.
BOOST_AUTO_TEST_CASE(names_the_families_types_and_writes_their_header) {
  using tune::CandidateShape;
  BOOST_TEST(CandidateShape::of(tune::Config::object(), 3).type() ==
             "cacc::models::ThesisFamily<32, 64, 128, 128, 3>");
  BOOST_TEST(CandidateShape::of({{"family", "profile"}}, 3).type() ==
             "cacc::models::ProfileFamily<cacc::models::profile_bins, 2, 16, 32, 32, 3>");
  BOOST_TEST(CandidateShape::of({{"filters", 4}, {"units", 8}}, 2).type() ==
             "cacc::models::ThesisFamily<4, 4, 4, 8, 2>");
  const auto p = CandidateShape::of({{"family", "profile"}, {"filters", 5}, {"units", 7}}, 3);
  BOOST_TEST(p.type() == "cacc::models::ProfileFamily<cacc::models::profile_bins, 2, 2, 5, 7, 3>");
  const std::string h = codegen::candidate_header(p, "filters=5 units=7", "{\"filters\":5}");
  for (const char* want :
       {"// Generated by cacc-tune for {\"filters\":5}. Do not edit.\n",
        "#pragma once\n#include \"cacc/models/profile.hpp\"\n",
        "using Candidate = cacc::models::ProfileFamily<cacc::models::profile_bins, "
        "2, 2, 5, 7, 3>;\n",
        "candidate_name = \"filters=5 units=7\";\n",
        "candidate_type = \"cacc::models::ProfileFamily<"})
    BOOST_TEST(h.find(want) != std::string::npos, want << " not in\n" << h);
  BOOST_TEST(error_of([] {
               CandidateShape::of({{"family", "resnet"}}, 3);
             }) == "\"resnet\" is not a family");
  BOOST_TEST(error_of([] {
               CandidateShape::of({{"units", 0}}, 3);
             }).find("units >= 1") != std::string::npos);
}

BOOST_AUTO_TEST_SUITE_END()

BOOST_AUTO_TEST_SUITE(gaussian_process)

BOOST_AUTO_TEST_CASE(posterior_and_likelihood_equal_scikit_learn) {
  const auto j = fixture("gp.json");
  const auto& f = j["fixed"];
  const std::size_t n = j["X"].size();
  Points X{Eigen::Index(n), 3};
  Eigen::VectorXd y{Eigen::Index(n)};
  for (std::size_t i = 0; i < n; ++i) {
    for (int d = 0; d < 3; ++d) X(Eigen::Index(i), d) = j["X"][i][std::size_t(d)].get<double>();
    y[Eigen::Index(i)] = j["y"][i].get<double>();
  }
  GpHyper h{f["length"].get<std::vector<double>>(), f["signal"].get<double>(),
            f["noise"].get<double>()};
  const GaussianProcess gp(X, y, h);
  BOOST_TEST(std::abs(gp.log_marginal_likelihood() - f["log_marginal_likelihood"].get<double>()) <
             1e-9);
  for (std::size_t t = 0; t < j["X_test"].size(); ++t) {
    const auto [m, s] = gp.predict(j["X_test"][t].get<std::vector<double>>());
    BOOST_TEST(std::abs(m - f["mean"][t].get<double>()) < 1e-9);
    BOOST_TEST(std::abs(s - f["std"][t].get<double>()) < 1e-9);
  }
}

BOOST_AUTO_TEST_CASE(fit_reaches_scikit_learns_optimum) {
  const auto j = fixture("gp.json");
  std::vector<std::vector<double>> xs;
  std::vector<double> ys;
  for (std::size_t i = 0; i < j["X"].size(); ++i)
    xs.push_back(j["X"][i].get<std::vector<double>>()), ys.push_back(j["y"][i].get<double>());
  const FittedGp gp(xs, ys);
  const double sk = j["fitted"]["log_marginal_likelihood"].get<double>();
  BOOST_TEST(gp.log_marginal_likelihood() > sk - 0.01, gp.log_marginal_likelihood()
                                                           << " vs " << sk);
  // It interpolates its (nearly noise-free) data in the targets' units.
  for (std::size_t i = 0; i < xs.size(); ++i)
    BOOST_TEST(std::abs(gp.predict(xs[i]).first - ys[i]) < 0.05);
}

BOOST_AUTO_TEST_CASE(acquisitions_by_hand) {
  // z = (0.7 - 0.5) / 0.2 = 1: EI = 0.2 Phi(1) + 0.2 phi(1) = 0.2 (0.841345 + 0.241971)
  BOOST_TEST(std::abs(expected_improvement(0.7, 0.2, 0.5) - 0.2 * (0.8413447461 + 0.2419707245)) <
             1e-9);
  BOOST_TEST(expected_improvement(0.4, 0.0, 0.5) == 0.0);
  BOOST_TEST(std::abs(expected_improvement(0.7, 0.0, 0.5) - 0.2) < 1e-15);
  // z = -1: 0.2 (-Phi(-1)) + 0.2 phi(1) = 0.2 (0.2419707245 - 0.1586552539)
  BOOST_TEST(std::abs(expected_improvement(0.3, 0.2, 0.5) - 0.2 * (0.2419707245 - 0.1586552539)) <
             1e-9);
  BOOST_TEST(std::abs(upper_confidence_bound(0.5, 0.1, 2.0) - 0.7) < 1e-15);
}

BOOST_AUTO_TEST_SUITE_END()

BOOST_AUTO_TEST_SUITE(trial_log)

BOOST_AUTO_TEST_CASE(states_have_their_log_names_and_unknown_ones_are_refused) {
  for (const auto& [state, text] : trial_state_names) {
    BOOST_TEST(name(state) == std::string(text));
    BOOST_TEST((trial_state(text) == state));
  }
  BOOST_TEST(name(TrialState::completed) == "completed");
  BOOST_TEST(error_of([] { trial_state("done"); }) == "unknown trial status 'done'");
}

// A Hyperband trial's line, field by field as docs/tuning.md lists them, and back.
BOOST_AUTO_TEST_CASE(a_line_holds_the_record_and_reads_back_as_it) {
  TrialRecord t;
  t.id = 7, t.config = {{"filters", 32}, {"optimiser", "adam"}}, t.hash = "ab12";
  t.epochs = 9, t.bracket = 1, t.round = 2, t.parent = 4;
  t.state = TrialState::completed, t.objective = 0.75, t.train_seconds = 12.5;
  t.metrics = {{"val_accuracy", 0.75}};
  LineContext c;
  c.elapsed_seconds = 100, c.time = 1700000000, c.compile_seconds = 8.5, c.latency_us = 190;
  const nlohmann::json j = log_line(t, c);
  BOOST_TEST(j.dump() == "{\"bracket\":1,\"compile_cached\":false,\"compile_seconds\":8.5,"
                         "\"config\":{\"filters\":32,\"optimiser\":\"adam\"},"
                         "\"elapsed_seconds\":100.0,\"epochs\":9,\"hash\":\"ab12\","
                         "\"latency_us\":190.0,\"metrics\":{\"val_accuracy\":0.75},"
                         "\"objective\":0.75,\"parent\":4,\"round\":2,\"status\":\"completed\","
                         "\"time\":1700000000,\"train_seconds\":12.5,\"trial_id\":7}");
  const TrialRecord r = record_of(j);
  BOOST_TEST(r.key() == t.key());
  BOOST_TEST(r.id == 7);
  BOOST_TEST(r.hash == "ab12");
  BOOST_TEST(r.parent == 4);
  BOOST_TEST((r.state == TrialState::completed));
  BOOST_TEST(r.objective == 0.75);
  BOOST_TEST(r.train_seconds == 12.5);
  BOOST_TEST(r.metrics == t.metrics);
  BOOST_TEST(r.finished());

  // a running trial outside Hyperband: no bracket fields, no objective, no training time
  TrialRecord p;
  p.id = 0, p.config = {{"filters", 64}}, p.epochs = 3, p.state = TrialState::running;
  const nlohmann::json q = log_line(p, {});
  for (const char* absent : {"bracket", "objective", "train_seconds", "metrics", "compile_seconds",
                             "latency_us", "error"})
    BOOST_TEST(!q.contains(absent), absent);
  BOOST_TEST(!record_of(q).finished());
  BOOST_TEST(std::isnan(record_of(q).objective));
}

// A log as a killed search leaves it, written by hand: what a resume takes from it.
BOOST_AUTO_TEST_CASE(resume_takes_finished_trials_and_totals_and_tolerates_a_cut_off_end) {
  test::TempDir dir;
  const auto path = dir.path / "trials.jsonl";
  {
    std::ofstream os(path);
    os << R"({"trial_id":0,"config":{"f":1},"hash":"a","status":"running","epochs":2,"elapsed_seconds":10,"compile_seconds":8,"compile_cached":false})"
          "\n"
       << R"({"trial_id":0,"config":{"f":1},"hash":"a","status":"completed","epochs":2,"elapsed_seconds":40,"objective":0.5,"train_seconds":30,"compile_seconds":8,"compile_cached":false})"
          "\n"
       << R"({"trial_id":1,"config":{"f":2},"hash":"b","status":"running","epochs":2,"elapsed_seconds":45,"compile_seconds":6,"compile_cached":true})"
          "\n"
       << R"({"trial_id":1,"config":{"f":2},"hash":"b","status":"failed","epochs":2,"elapsed_seconds":50,"train_seconds":5,"error":"killed by signal Killed"})"
          "\n"
       << R"({"trial_id":2,"config":{"f":3},"hash":"a","status":"rejected","epochs":2,"elapsed_seconds":55})"
          "\n"
       << R"({"trial_id":3,"config":{"f":4},"hash":"c","status":"running","epochs":2,"elapsed_seconds":60,"compile_seconds":7,"compile_cached":false})"
          "\n"
       << R"({"trial_id":3,"config":{"f":4},"hash":"c","sta)";
  }
  const auto r = TrialLog(path).load();
  BOOST_TEST(r.cut_off_line == 7);
  BOOST_TEST(r.next_id == 4);
  BOOST_TEST(r.elapsed_seconds == 60.0);
  BOOST_TEST(r.train_seconds == 35.0);
  BOOST_TEST(r.compile_seconds == 15.0); // a once and c once; b came from the cache
  BOOST_TEST(r.finished.size() == 3u);   // trial 3 was running: it runs again
  TrialRecord want;
  want.config = {{"f", 2}}, want.epochs = 2;
  BOOST_TEST_REQUIRE(r.finished.count(want.key()) == 1u);
  const TrialRecord& failed = r.finished.at(want.key());
  BOOST_TEST((failed.state == TrialState::failed));
  BOOST_TEST(failed.error == "killed by signal Killed");

  // appended lines follow; an absent log is an empty one
  TrialLog(path).append(log_line(
      record_of(nlohmann::json::parse(R"({"trial_id":9,"config":{},"status":"pending"})")), {}));
  BOOST_TEST(TrialLog(dir.path / "none.jsonl").load().next_id == 0);
}

BOOST_AUTO_TEST_CASE(a_bad_line_before_others_is_an_error_naming_the_file_and_line) {
  test::TempDir dir;
  const auto path = dir.path / "trials.jsonl";
  const auto write = [&](const std::string& second) {
    std::ofstream os(path);
    os << R"({"trial_id":0,"config":{},"status":"completed","epochs":1})"
          "\n"
       << second << "\n"
       << R"({"trial_id":1,"config":{},"status":"completed","epochs":2})"
          "\n";
  };
  write("{\"trial_id\":");
  BOOST_TEST(error_of([&] { TrialLog(path).load(); }) ==
             path.string() + ": line 2 is corrupt (not JSON) and more trials follow it");
  write(R"({"trial_id":5,"config":{},"status":"finished"})");
  BOOST_TEST(error_of([&] { TrialLog(path).load(); }) ==
             path.string() + ": line 2 is not a trial record (unknown trial status 'finished')");
  write(R"({"config":{},"status":"completed"})");
  BOOST_TEST(error_of([&] { TrialLog(path).load(); }).find(": line 2 is not a trial record (") !=
             std::string::npos);
  // writing into a directory that is not there fails loudly, naming the file
  BOOST_TEST(error_of([&] { TrialLog(dir.path / "no" / "t.jsonl").append({}); }) ==
             (dir.path / "no" / "t.jsonl").string() + ": cannot write");
}

BOOST_AUTO_TEST_SUITE_END()

BOOST_AUTO_TEST_SUITE(toolchain)

namespace fs = std::filesystem;

void write(const fs::path& p, const std::string& text) { std::ofstream(p) << text; }
void set_age(const fs::path& p, int seconds_before, fs::file_time_type now) {
  fs::last_write_time(p, now - std::chrono::seconds(seconds_before));
}

BOOST_AUTO_TEST_CASE(a_precompiled_header_is_stale_when_one_of_its_own_headers_is_newer) {
  test::TempDir dir;
  const auto gch = dir.path / "pch.hpp.gch", depfile = dir.path / "pch.d";
  const auto a = dir.path / "a.hpp", b = dir.path / "b.hpp", other = dir.path / "other.hpp";
  for (const auto& p : {gch, a, b, other}) write(p, "x");
  write(depfile, gch.string() + ": " + a.string() + " \\\n " + b.string() + "\n");
  const auto now = fs::file_time_type::clock::now();
  set_age(gch, 100, now), set_age(a, 200, now), set_age(b, 150, now), set_age(other, 10, now);
  // other.hpp is newer, but the header was not made from it
  BOOST_TEST(!newer_dependency(gch, depfile, {a, b, other}));
  // without the dependency file every source counts
  BOOST_TEST(newer_dependency(gch, dir.path / "none.d", {a, b, other}).value() == other);
  set_age(b, 50, now);
  BOOST_TEST(newer_dependency(gch, depfile, {}).value() == b);
  set_age(b, 150, now);
  fs::remove(a); // a dependency gone: stale too
  BOOST_TEST(newer_dependency(gch, depfile, {}).value() == a);
  BOOST_TEST(!newer_dependency(dir.path / "no.gch", depfile, {a})); // none made: nothing stale
}

BOOST_AUTO_TEST_CASE(loads_the_file_cmake_writes_and_leaves_out_a_stale_pch) {
  test::TempDir dir;
  fs::create_directories(dir.path / "apps");
  fs::create_directories(dir.path / "include");
  const auto source = dir.path / "apps" / "trial.cpp", header = dir.path / "include" / "h.hpp";
  const auto pch = dir.path / "pch.hpp";
  write(source, "int main() {}\n"), write(header, "#pragma once\n"),
      write(pch.string() + ".gch", "");
  const auto file = dir.path / "toolchain.txt";
  write(file, "# comment\n[compiler]\n/usr/bin/c++\n[version]\nGNU 12\n[source]\n" +
                  source.string() + "\n[compile]\n-O3\n-include\n" + pch.string() +
                  "\n[link]\n\n-pthread\n");
  const auto now = fs::file_time_type::clock::now();
  set_age(header, 100, now), set_age(source, 100, now), set_age(pch.string() + ".gch", 50, now);
  const Toolchain t = Toolchain::load(file);
  BOOST_TEST(t.compiler == "/usr/bin/c++");
  BOOST_TEST(t.version == "GNU 12");
  BOOST_TEST(t.launcher.empty());
  BOOST_TEST(t.source == source.string());
  BOOST_TEST((t.compile == std::vector<std::string>{"-O3", "-include", pch.string()}));
  BOOST_TEST((t.link == std::vector<std::string>{"-pthread"}));
  // a header of the tree changes: a new fingerprint, and the pch (made before it) is left out
  write(header, "#pragma once\nint f();\n");
  const Toolchain u = Toolchain::load(file);
  BOOST_TEST(u.fingerprint != t.fingerprint);
  BOOST_TEST((u.compile == std::vector<std::string>{"-O3"}));
  write(file, "[compiler]\n/usr/bin/c++\n");
  BOOST_TEST(error_of([&] { Toolchain::load(file); }) ==
             file.string() + ": not a cacc-tune toolchain file (rebuild cacc)");
  BOOST_TEST(error_of([&] { Toolchain::load(dir.path / "none.txt"); }) ==
             (dir.path / "none.txt").string() + ": cannot read");
}

BOOST_AUTO_TEST_CASE(an_installed_toolchain_names_its_files_relative_to_itself) {
  test::TempDir dir; // a prefix chosen at install time: PREFIX/share/cacc/tune/toolchain.txt
  const auto tune = dir.path / "share" / "cacc" / "tune";
  fs::create_directories(tune / "src" / "apps");
  fs::create_directories(dir.path / "lib" / "cacc");
  write(tune / "src" / "apps" / "cacc-trial.cpp", "int main() {}\n");
  write(dir.path / "lib" / "cacc" / "libt.a", "archive 1");
  write(tune / "toolchain.txt",
        "[compiler]\n/usr/bin/c++\n[source]\n@TOOLCHAIN_DIR@/src/apps/cacc-trial.cpp\n"
        "[compile]\n-I@TOOLCHAIN_DIR@/src/apps\n-I@TOOLCHAIN_DIR@/../../../include\n[link]\n"
        "@TOOLCHAIN_DIR@/../../../lib/cacc/libt.a\n");
  const Toolchain t = Toolchain::load(tune / "toolchain.txt");
  const std::string here = tune.lexically_normal().string();
  BOOST_TEST(t.source == here + "/src/apps/cacc-trial.cpp");
  BOOST_TEST((t.compile == std::vector<std::string>{"-I" + here + "/src/apps",
                                                    "-I" + here + "/../../../include"}));
  BOOST_TEST(t.link.at(0) == here + "/../../../lib/cacc/libt.a");
  BOOST_TEST(fs::exists(t.source));
  // the installed library counts in the fingerprint as the build tree's does
  write(dir.path / "lib" / "cacc" / "libt.a", "archive 2");
  BOOST_TEST(Toolchain::load(tune / "toolchain.txt").fingerprint != t.fingerprint);
}

BOOST_AUTO_TEST_SUITE_END()

BOOST_AUTO_TEST_SUITE(proposers)

Space space_of(const std::string& params) {
  return Space::parse(nlohmann::json::parse("{\"parameters\": [" + params + "]}"), "space.json");
}
const std::string filters_1_to(int n) {
  std::string v;
  for (int k = 1; k <= n; ++k) v += (k > 1 ? ", " : "") + std::to_string(k);
  return R"({"name": "filters", "role": "shape", "values": [)" + v + R"(], "default": 1})";
}
const char* lr =
    R"({"name": "lr", "flag": "--learning-rate", "values": [0.1, 0.01], "default": 0.1})";

/// The records a scheduler would keep of proposals: ids in order, in the given state.
struct Log {
  std::vector<TrialRecord> records;
  void add(const std::vector<Proposal>& ps, TrialState s = TrialState::running) {
    for (const auto& p : ps) {
      TrialRecord t;
      t.id = int(records.size()), t.config = p.config, t.epochs = p.epochs;
      t.bracket = p.bracket, t.round = p.round, t.parent = p.parent, t.state = s;
      records.push_back(t);
    }
  }
  Trials view() const {
    Trials v;
    for (const auto& t : records) v.push_back(&t);
    return v;
  }
};

BOOST_AUTO_TEST_CASE(random_draws_distinct_configurations_up_to_the_budget_and_the_room) {
  const Space s = space_of(filters_1_to(3) + ", " + lr); // 6 configurations
  RandomProposer r(s, 4, 5, 1);
  Log log;
  const auto first = r.propose(log.view(), {2, 2});
  BOOST_TEST(first.size() == 2u); // the room
  log.add(first);
  log.add(r.propose(log.view(), {10, 10}));
  BOOST_TEST(log.records.size() == 4u); // --max-trials
  BOOST_TEST(r.propose(log.view(), {10, 10}).empty());
  std::set<std::string> seen;
  for (const auto& t : log.records) {
    seen.insert(t.config.dump());
    BOOST_TEST(t.epochs == 5);
    BOOST_TEST(t.bracket == -1);
  }
  BOOST_TEST(seen.size() == 4u);
}

BOOST_AUTO_TEST_CASE(a_rejected_shape_rules_out_every_shape_at_least_as_large) {
  const Space s = space_of(filters_1_to(3) + ", " + lr);
  Log log;
  log.add({{{{"filters", 2}, {"lr", 0.1}}, 5}}, TrialState::rejected);
  RandomProposer r(s, 6, 5, 7);
  const auto p = r.propose(log.view(), {10, 10});
  // filters 1 with either rate is all that is left: 2 (the other rate) and 3 are over the budget
  BOOST_TEST_REQUIRE(p.size() == 2u);
  for (const auto& q : p) BOOST_TEST(q.config["filters"] == 1);
  // a family is not a size: a rejected thesis shape says nothing of a profile one
  const Space f = space_of(R"({"name": "family", "role": "shape", "values": ["thesis", "profile"],
                            "default": "thesis"}, )" +
                           filters_1_to(3));
  Drawer d(f, 1);
  Log rej;
  rej.add({{{{"family", "thesis"}, {"filters", 2}}, 1}}, TrialState::rejected);
  BOOST_TEST(d.over_budget({{"family", "thesis"}, {"filters", 3}}, rej.view()));
  BOOST_TEST(!d.over_budget({{"family", "thesis"}, {"filters", 1}}, rej.view()));
  BOOST_TEST(!d.over_budget({{"family", "profile"}, {"filters", 3}}, rej.view()));
}

BOOST_AUTO_TEST_CASE(hyperband_runs_its_schedule_round_by_round_keeping_the_best) {
  const Space s = space_of(filters_1_to(12));
  HyperbandProposer h(s, 9, 3, 1);
  const auto& plan = h.schedule();
  BOOST_TEST_REQUIRE(plan.size() >= 3u);
  BOOST_TEST_REQUIRE(plan[1].round == 1);
  Log log;
  const auto r0 = h.propose(log.view(), {1, 1}); // a round comes whole, whatever the room
  BOOST_TEST_REQUIRE(int(r0.size()) == plan[0].configs);
  log.add(r0);
  BOOST_TEST(h.propose(log.view(), {1, 1}).empty()); // the round runs
  for (auto& t : log.records) {
    BOOST_TEST(t.bracket == plan[0].bracket);
    BOOST_TEST(t.round == 0);
    BOOST_TEST(t.epochs == plan[0].epochs);
    t.state = TrialState::completed, t.objective = t.config["filters"].get<double>() / 100;
  }
  // the next round: the plan[1].configs largest filters (the best objectives), each from its trial
  std::vector<int> best;
  for (const auto& t : log.records) best.push_back(t.config["filters"].get<int>());
  std::sort(best.rbegin(), best.rend());
  const auto r1 = h.propose(log.view(), {1, 1});
  BOOST_TEST_REQUIRE(int(r1.size()) == plan[1].configs);
  for (std::size_t k = 0; k < r1.size(); ++k) {
    BOOST_TEST(r1[k].config["filters"] == best[k]);
    BOOST_TEST(r1[k].round == 1);
    BOOST_TEST(r1[k].epochs == plan[1].epochs);
    BOOST_TEST(log.records[std::size_t(r1[k].parent)].config == r1[k].config);
  }
  // a failed trial does not go on; the rest of the bracket and the next ones follow
  log.add(r1, TrialState::completed);
  log.records.back().state = TrialState::failed;
  std::size_t at = 2;
  for (; at < plan.size(); ++at) {
    auto next = h.propose(log.view(), {1, 1});
    if (plan[at].round > 0) {
      BOOST_TEST(int(next.size()) <= plan[at].configs);
      for (const auto& p : next)
        BOOST_TEST(log.records[std::size_t(p.parent)].state == TrialState::completed);
    } else {
      BOOST_TEST(int(next.size()) == plan[at].configs);
    }
    for (const auto& p : next) BOOST_TEST(p.bracket == plan[at].bracket);
    const std::size_t from = log.records.size();
    log.add(next, TrialState::completed);
    for (std::size_t k = from; k < log.records.size(); ++k)
      log.records[k].objective = log.records[k].config["filters"].get<double>() / 100;
  }
  BOOST_TEST(h.propose(log.view(), {1, 1}).empty()); // the schedule is done
}

BOOST_AUTO_TEST_CASE(bayesian_waits_for_results_unless_nothing_would_run) {
  const Space s = space_of(filters_1_to(7));
  using B = BayesianProposer;
  B b(s, 7, 3, 2, B::Acquisition::expected_improvement, 1);
  Log log;
  const auto init = b.propose(log.view(), {2, 2}); // the initial points: random
  BOOST_TEST(init.size() == 2u);
  log.add(init);
  log.records[0].state = TrialState::completed, log.records[0].objective = 0.5;
  // one result: no GP yet; one trial runs, so wait ...
  BOOST_TEST(b.propose(log.view(), {1, 0}).empty());
  // ... unless nothing else would run
  BOOST_TEST(b.propose(log.view(), {1, 1}).size() == 1u);
}

// The GP's choice where the answer is plain: the results rise to a peak at 6 of 1..7; of the
// untried 3, 4, 5 expected improvement picks the one beside the peak.
BOOST_AUTO_TEST_CASE(bayesian_proposes_next_to_the_best_and_never_what_is_open) {
  const Space s = space_of(filters_1_to(7));
  using B = BayesianProposer;
  B b(s, 10, 3, 2, B::Acquisition::expected_improvement, 1);
  Log log;
  for (const auto& [f, y] :
       std::vector<std::pair<int, double>>{{1, 0.10}, {2, 0.15}, {6, 0.90}, {7, 0.85}}) {
    log.add({{{{"filters", f}}, 3}}, TrialState::completed);
    log.records.back().objective = y;
  }
  const auto p = b.propose(log.view(), {1, 1});
  BOOST_TEST_REQUIRE(p.size() == 1u);
  BOOST_TEST(p[0].config["filters"] == 5);
  log.add(p); // running: it stands in with the worst result and is not proposed again
  const auto q = b.propose(log.view(), {2, 2});
  BOOST_TEST_REQUIRE(q.size() == 2u);
  std::set<int> got{q[0].config["filters"].get<int>(), q[1].config["filters"].get<int>()};
  BOOST_TEST((got == std::set<int>{3, 4}));
  log.add(q);
  BOOST_TEST(b.propose(log.view(), {5, 5}).empty()); // every configuration tried (budget: 10)
}

BOOST_AUTO_TEST_CASE(fixed_proposes_the_defaults_once) {
  const Space s = space_of(filters_1_to(3) + ", " + lr);
  FixedProposer f(s, 40);
  Log log;
  const auto p = f.propose(log.view(), {3, 3});
  BOOST_TEST_REQUIRE(p.size() == 1u);
  BOOST_TEST(p[0].config == s.defaults());
  BOOST_TEST(p[0].epochs == 40);
  log.add(p, TrialState::completed);
  BOOST_TEST(f.propose(log.view(), {3, 3}).empty());
}

BOOST_AUTO_TEST_SUITE_END()

// The search itself (cacc/tune/search.hpp), driven by a scripted executor: no process, no
// compiler. Shapes are `filters` 1..n; the script says what each job's steps report.
BOOST_AUTO_TEST_SUITE(search)

namespace fs = std::filesystem;

// A trial's end in trials.jsonl: a SIGKILL while the kernel's OOM count rose is out of memory
// (with the peak resident memory); the same signal without it, or an exit code, as before.
BOOST_AUTO_TEST_CASE(an_out_of_memory_kill_is_named_as_such) {
  const int killed = SIGKILL, exited = 1 << 8; // wait statuses: signal 9; exit code 1
  BOOST_TEST(describe_training_end(killed, 3, 12200, 4) ==
             "out of memory: killed by the kernel's OOM killer at 12200 MB resident (a smaller "
             "--batch-size, fewer --jobs, or a smaller shape)");
  BOOST_TEST(describe_training_end(killed, 3, 12200, 3) == "killed by signal Killed");
  BOOST_TEST(describe_training_end(killed, -1, 12200, -1) == "killed by signal Killed");
  BOOST_TEST(describe_training_end(exited, 3, 100, 4) == "exit code 1");
  BOOST_TEST(describe_training_end(SIGTERM, 3, -1, 4) == "killed by signal Terminated");
  // every trial's share of the node: 90 % of it over the trials training at once
  const auto one = memory_share_flags(1), four = memory_share_flags(4);
  BOOST_TEST_REQUIRE(one.size() == 2u);
  BOOST_TEST(one[0] == "--max-memory-mb");
  BOOST_TEST(std::abs(std::stod(one[1]) / std::stod(four[1]) - 4) < 0.01);
  BOOST_TEST(std::abs(std::stod(one[1]) - 0.9 * double(machine_memory()) / 1e6) < 1);
  // /proc/meminfo's MemTotal against the C library's count of physical pages
  const double pages = double(sysconf(_SC_PHYS_PAGES)) * double(sysconf(_SC_PAGESIZE));
  BOOST_TEST(std::abs(double(machine_memory()) - pages) < 1e6);
}

Space space_of(const std::string& params) {
  return Space::parse(nlohmann::json::parse("{\"parameters\": [" + params + "]}"), "space.json");
}
const std::string space_text =
    R"({"parameters": [{"name": "filters", "role": "shape", "values": [1, 2, 3], "default": 1},)"
    R"( {"name": "lr", "flag": "--learning-rate", "values": [0.1, 0.01], "default": 0.1}]})";

/// One candidate per `filters`, its build log saying which.
struct Shapes : Candidates {
  fs::path dir;
  std::map<int, Candidate> all;
  std::vector<int> built; ///< the shapes build() was asked for, in order
  Candidate& of(const Config& c) override {
    const int f = c.at("filters").get<int>();
    Candidate& k = all[f];
    if (k.hash.empty())
      k.hash = "f" + std::to_string(f), k.type = "Net<" + std::to_string(f) + ">",
      k.binary = "trainer-" + std::to_string(f);
    return k;
  }
  Build build(Candidate& k) override {
    built.push_back(std::stoi(k.hash.substr(1)));
    k.build_log = (dir / (k.hash + ".log")).string();
    std::ofstream(k.build_log) << "candidate.hpp:1: error: " << k.type << " does not fit\n";
    Build b;
    b.compile.argv = {"c++", k.hash}, b.binary = k.binary;
    return b;
  }
  void keep_latency(Candidate& k, double us) override { k.latency_us = us; }
};

/// Runs one job per poll, in the order started; `steps` gives what it reports.
struct Script : Executor {
  int slots_ = 1;
  std::vector<Job> started;
  std::vector<Job> active;
  std::function<std::vector<Event>(const Job&, int attempt)> steps;
  std::map<int, int> attempts;
  int slots() const override { return slots_; }
  int idle() const override { return 0; }
  bool can_start(bool) const override { return int(active.size()) < slots_; }
  void start(Job j) override {
    started.push_back(j);
    active.push_back(std::move(j));
  }
  std::vector<Event> poll() override {
    if (active.empty()) return {};
    const Job j = active.front();
    active.erase(active.begin());
    return steps(j, attempts[j.trial]++);
  }
  void interrupt() override {}
  std::vector<std::string> report(double) const override { return {"script"}; }
};

/// The trial's config from its command line: `trainer-F ... --learning-rate LR`.
std::pair<int, double> shape_and_rate(const Job& j) {
  const auto& a = j.train.argv;
  const auto at = std::find(a.begin(), a.end(), "--learning-rate");
  return {std::stoi(a.front().substr(8)), std::stod(*(at + 1))};
}

/// What a trial trainer leaves: result.json (val_accuracy) and model.h5, in its folder.
Event trained(const Job& j, double val_accuracy) {
  const fs::path dir = fs::path(j.train.log).parent_path();
  std::ofstream(dir / "result.json") << nlohmann::json{{"val_accuracy", val_accuracy}}.dump();
  std::ofstream(dir / "model.h5") << "model of trial " << j.trial;
  return {Event::trained, j.trial, 0, 1.5};
}

/// The usual steps of a job: built, measured at 100 us per filter, trained to 0.5 + filters/10
/// + the learning rate.
std::vector<Event> success(const Job& j) {
  const auto [f, lr] = shape_and_rate(j);
  std::vector<Event> e;
  if (j.build) e.push_back({Event::built, j.trial, 0, 4.0});
  if (j.latency) e.push_back({Event::measured, j.trial, 0, 0.1, 100.0 * f});
  e.push_back(trained(j, 0.5 + f / 10.0 + lr));
  return e;
}

std::vector<nlohmann::json> lines_of(const fs::path& p) {
  std::vector<nlohmann::json> out;
  std::ifstream is(p);
  for (std::string l; std::getline(is, l);) out.push_back(nlohmann::json::parse(l));
  return out;
}

struct Fixture {
  test::TempDir dir;
  SearchOptions o;
  Space space = Space::parse(nlohmann::json::parse(space_text), "space.json");
  Shapes shapes;
  Script script;
  Fixture() {
    o.work_dir = (dir.path / "w").string(), o.dataset = (dir.path / "data").string();
    o.max_trials = 6, o.max_epochs = 2, o.seed = 3;
    shapes.dir = dir.path;
  }
  SearchResult run() {
    Search s(o, space, space_text, shapes, script);
    return s.run();
  }
};

BOOST_AUTO_TEST_CASE(each_shape_is_built_and_measured_once_and_the_best_trial_wins) {
  Fixture f;
  f.script.steps = [](const Job& j, int) { return success(j); };
  const SearchResult r = f.run();
  BOOST_TEST_REQUIRE(r.best.has_value());
  BOOST_TEST(r.summary.rows.size() == 6u); // every configuration
  BOOST_TEST(f.shapes.built.size() == 3u); // three shapes, one build each
  std::set<int> built_before;
  for (const Job& j : f.script.started) {
    const int shape = shape_and_rate(j).first;
    // the first job of a shape builds and measures it; every later one finds it ready
    BOOST_TEST(bool(j.build) == !built_before.count(shape));
    BOOST_TEST(bool(j.latency) == !built_before.count(shape));
    built_before.insert(shape);
    BOOST_TEST(j.train.argv.front() == "trainer-" + std::to_string(shape));
    BOOST_TEST((std::find(j.train.argv.begin(), j.train.argv.end(), "--epochs") + 1)->c_str() ==
               std::string("2"));
  }
  BOOST_TEST(r.best->config["filters"] == 3);
  BOOST_TEST(r.best->config["lr"] == 0.1);
  BOOST_TEST(r.best->objective == 0.5 + 0.3 + 0.1, boost::test_tools::tolerance(1e-12));
  BOOST_TEST(r.summary.compile_seconds == 12.0); // 3 builds of 4 s
  BOOST_TEST(r.summary.compiled == 3);
  BOOST_TEST(r.summary.notes == std::vector<std::string>{"script"});
  // best.h5 is the best trial's model
  BOOST_TEST(test::read_text(r.summary.best_model) ==
             "model of trial " + std::to_string(r.best->id));
  const auto log = lines_of(f.o.work_dir + "/trials.jsonl");
  BOOST_TEST(log.size() == 12u); // running and completed, per trial
  for (const auto& l : log)
    if (l["status"] == "completed")
      BOOST_TEST(l["latency_us"] == 100.0 * l["config"]["filters"].get<int>());
}

BOOST_AUTO_TEST_CASE(a_failed_build_fails_its_shapes_trials_and_the_search_goes_on) {
  Fixture f;
  f.script.steps = [](const Job& j, int) -> std::vector<Event> {
    if (j.build && shape_and_rate(j).first == 2) return {{Event::built, j.trial, 1 << 8, 2.0}};
    return success(j);
  };
  const SearchResult r = f.run();
  BOOST_TEST_REQUIRE(r.best.has_value());
  BOOST_TEST(std::count(f.shapes.built.begin(), f.shapes.built.end(), 2) == 1); // never again
  int failed = 0;
  for (const auto& row : r.summary.rows) {
    const bool two = row.config.find("filters=2") != std::string::npos;
    BOOST_TEST(row.status == (two ? "failed" : "completed"), row.config);
    failed += row.status == "failed";
  }
  BOOST_TEST(failed == 2);
  for (const auto& l : lines_of(f.o.work_dir + "/trials.jsonl"))
    if (l["status"] == "failed") {
      const std::string e = l["error"];
      BOOST_TEST(e.find("compile of Net<2> failed (exit code 1)") != std::string::npos, e);
      BOOST_TEST(e.find("error: Net<2> does not fit") != std::string::npos, e);
    }
}

BOOST_AUTO_TEST_CASE(a_lost_job_runs_again_while_retries_allow_then_fails) {
  for (const int retries : {1, 0}) {
    Fixture f;
    f.o.retries = retries, f.o.max_trials = 2;
    // trial 0's first job is lost mid-build: its shape must be built again by the rerun
    f.script.steps = [](const Job& j, int attempt) -> std::vector<Event> {
      if (j.trial == 0 && attempt == 0) {
        Event e{Event::lost, j.trial};
        e.error = "worker rank 2 lost";
        return {e};
      }
      return success(j);
    };
    const SearchResult r = f.run();
    const auto log = lines_of(f.o.work_dir + "/trials.jsonl");
    std::vector<std::string> trial0;
    for (const auto& l : log)
      if (l["trial_id"] == 0) trial0.push_back(l["status"]);
    if (retries == 1) {
      BOOST_TEST(trial0 ==
                     (std::vector<std::string>{"running", "retrying", "running", "completed"}),
                 nlohmann::json(trial0).dump());
      BOOST_TEST(f.script.started.size() == 3u);
      BOOST_TEST((f.script.started[1].build || f.script.started[2].build));
    } else {
      BOOST_TEST(trial0 == (std::vector<std::string>{"running", "failed"}),
                 nlohmann::json(trial0).dump());
      BOOST_TEST(r.summary.rows.at(0).status == "failed");
    }
  }
}

BOOST_AUTO_TEST_CASE(a_shape_over_the_latency_budget_is_rejected_and_never_run_again) {
  Fixture f;
  f.o.latency_budget_us = 250; // filters 3 measures 300 us
  f.script.steps = [](const Job& j, int) -> std::vector<Event> {
    const int shape = shape_and_rate(j).first;
    if (shape == 3 && j.latency)
      return {{Event::built, j.trial, 0, 1.0},
              {Event::measured, j.trial, 0, 0.1, 300.0},
              {Event::rejected, j.trial}};
    BOOST_TEST(shape != 3); // no training of the rejected shape
    return success(j);
  };
  BOOST_TEST(f.script.can_start(true));
  const SearchResult r = f.run();
  BOOST_TEST_REQUIRE(r.best.has_value());
  BOOST_TEST(r.best->config["filters"] == 2);
  int rejected = 0;
  for (const auto& row : r.summary.rows) rejected += row.status == "rejected";
  BOOST_TEST(rejected >= 1);
  for (const Job& j : f.script.started) BOOST_TEST(j.budget_us == 250.0);
}

// One search a work directory: a second one (here: while the first holds the lock) is refused in
// one line naming the holder's pid, before it reads or writes anything there; the lock goes with
// its holder.
BOOST_AUTO_TEST_CASE(a_busy_work_directory_is_refused) {
  Fixture f;
  f.script.steps = [](const Job& j, int) { return success(j); };
  fs::create_directories(f.o.work_dir);
  {
    const WorkDirLock first(f.o.work_dir); // another search's
    const std::string e = test::error_of([&] { f.run(); });
    BOOST_TEST(e == f.o.work_dir + ": another cacc-tune (pid " + std::to_string(::getpid()) +
                        ") is running a search in this work directory; wait for it to end, or "
                        "choose another --work-dir",
               e);
    BOOST_TEST(!fs::exists(fs::path(f.o.work_dir) / "search.json"));
    BOOST_TEST(f.script.started.empty());
  }
  BOOST_TEST(f.run().best.has_value()); // released with its holder
  f.o.resume = true;                    // and a resume takes it again
  BOOST_CHECK_NO_THROW(f.run());
}

// A failed step says why: how its process ended and its last line, or that it printed nothing;
// an exit code 0 without the line the step reads says so ("failed: exit code 0:" said nothing).
BOOST_AUTO_TEST_CASE(a_failed_step_says_why) {
  test::TempDir d;
  const fs::path empty = d / "empty.txt", said = d / "said.txt";
  std::ofstream(empty).flush();
  std::ofstream(said) << "first\ncacc-train: error: --epochs: 0 is not >= 1\n\n";
  BOOST_TEST(failure_text(0, empty, "a 'latency_us median=' line") ==
             "exit code 0 without a 'latency_us median=' line; it printed nothing (" +
                 empty.string() + ")");
  BOOST_TEST(failure_text(1 << 8, said) ==
             "exit code 1; its last line: cacc-train: error: --epochs: 0 is not >= 1");
  BOOST_TEST(failure_text(SIGSEGV, said).rfind("killed by signal Segmentation fault; its", 0) ==
             0u);
  // A trial whose training failed records that, with its trainer's last line.
  Fixture f;
  f.o.max_trials = 1;
  f.script.steps = [](const Job& j, int) {
    auto e = success(j);
    std::ofstream(j.train.log) << "epoch 1\nSegfault in epoch 2\n";
    e.back() = {Event::trained, j.trial, SIGSEGV, 1.0};
    return e;
  };
  const SearchResult r = f.run();
  BOOST_TEST_REQUIRE(r.summary.rows.size() == 1u);
  BOOST_TEST(r.summary.rows[0].status == "failed");
  const auto log = lines_of(f.o.work_dir + "/trials.jsonl");
  BOOST_TEST(log.back()["error"] ==
             "killed by signal Segmentation fault; its last line: Segfault in epoch 2");
}

BOOST_AUTO_TEST_SUITE_END()
