// The training run of cacc/jobs/ called as a function (what cacc-train and every cacc-tune trial
// trainer do): on a small network and hand-made data, its model, history and outcome are checked
// against what the saved model itself gives, against a run trained alone, and against the rules
// the docs state (member seeds, grouped validation, the order of the outputs).
#include "cacc/data/split.hpp"
#include "cacc/io/model_file.hpp"
#include "cacc/jobs/train_logs.hpp"
#include "cacc/jobs/train_options.hpp"
#include "cacc/jobs/train_run.hpp"
#include "cacc/layers/layers.hpp"
#include "common/files.hpp"
#include "error_of.hpp"

#include <boost/test/unit_test.hpp>

#include <cstdio>
#include <filesystem>
#include <fstream>

using namespace cacc;
namespace fs = std::filesystem;

namespace {

using Flat = Sequential<Input<4, 4, 1>, Flatten, Dense<3>, Softmax>;

/// n samples of 4 x 4: class c lights pixel c (and a little noise); 10 samples a group.
jobs::TrainData toy(std::size_t n) {
  jobs::TrainData d;
  Rng r(5);
  d.shape = DynShape{4, 4, 1};
  d.x.assign(n * 16, 0.0f);
  for (std::size_t i = 0; i < n; ++i) {
    const auto c = std::uint8_t(i % 3);
    d.y.push_back(c);
    d.group.push_back(std::int64_t(i / 10));
    d.joint.push_back(int(i / 10) % 2 + 1);
    d.x[i * 16 + c] = 1.0f;
    for (int k = 0; k < 16; ++k) d.x[i * 16 + std::size_t(k)] += float(0.2 * r.normal());
  }
  d.source = "toy";
  d.recipe.classes = {"No Contact", "Contact", "Collision"};
  return d;
}

jobs::TrainArgs quiet(const test::TempDir& dir) {
  jobs::TrainArgs a;
  a.out = nullptr;
  a.epochs = 4, a.patience = 0, a.threads = 1, a.batch_size = 16;
  a.model = (dir.path / "m.h5").string();
  a.optimiser = train::OptimiserConfig::keras(train::OptimiserKind::adam);
  a.optimiser.learning_rate = 0.05;
  a.ema = 0; // (a few dozen steps: the weight average would still be the initialisation)
  return a;
}

} // namespace

BOOST_AUTO_TEST_SUITE(training_run)

BOOST_AUTO_TEST_CASE(the_saved_model_is_the_validated_one) {
  const test::TempDir dir;
  const jobs::TrainData d = toy(120);
  jobs::TrainArgs a = quiet(dir);
  a.ensemble = 2;
  a.result = (dir.path / "r.json").string();
  const nlohmann::json r = jobs::run_training(a, d, jobs::net_ops<Flat>());
  // The outputs, all there.
  for (const char* f :
       {"m.h5", "m.history.csv", "m.history.png", "m.history.member_2.csv", "r.json"})
    BOOST_TEST(fs::is_regular_file(dir.path / f), f);
  BOOST_TEST(nlohmann::json::parse(test::read_text(a.result)) == r);
  BOOST_TEST(r["ensemble"] == 2);
  BOOST_TEST(r["epochs"].size() == 4u);
  // The validation part is the grouped fold the docs state: 1 / 0.2 = 5 folds of whole groups,
  // seed + 17; the saved model's mean probabilities there give the reported accuracy.
  const auto fold = data::folds_of_groups(d.group, d.y, 3, 5, unsigned(a.seed) + 17);
  std::vector<float> vx;
  std::vector<std::uint8_t> vy;
  for (std::size_t i = 0; i < d.y.size(); ++i)
    if (fold[i] == 0) {
      vx.insert(vx.end(), d.x.begin() + std::ptrdiff_t(i * 16),
                d.x.begin() + std::ptrdiff_t(i * 16 + 16));
      vy.push_back(d.y[i]);
    }
  BOOST_REQUIRE(!vy.empty() && vy.size() < d.y.size());
  const io::Model m = io::load_model(a.model, Flat::topology());
  BOOST_TEST(m.all().size() == 2u);
  BOOST_TEST(m.info.classes == d.recipe.classes);
  const auto p = jobs::predict_probabilities(jobs::net_ops<Flat>(), m.all(), vx);
  std::size_t ok = 0;
  for (std::size_t i = 0; i < vy.size(); ++i) {
    const float* q = p.data() + 3 * i;
    ok += std::size_t(std::max_element(q, q + 3) - q) == vy[i];
  }
  BOOST_TEST(r["val_accuracy"].get<double>() == double(ok) / double(vy.size()),
             boost::test_tools::tolerance(1e-12));
  BOOST_TEST(r["val_accuracy"].get<double>() > 0.9); // the toy classes are easy

  // Member 0 is the network the same flags train without --ensemble (member m: seed S + 1000 m).
  const test::TempDir alone;
  jobs::TrainArgs one = quiet(alone);
  jobs::run_training(one, d, jobs::net_ops<Flat>());
  const io::Model single = io::load_model(one.model, Flat::topology());
  BOOST_TEST(single.all().size() == 1u);
  const auto kernel = [](const Weights& w) { // Dense's, the one layer with parameters
    for (const auto& l : w.layers)
      if (!l.arrays.empty()) return l.arrays[0];
    return std::vector<float>{};
  };
  BOOST_TEST(kernel(single.all()[0]) == kernel(m.all()[0]));
  BOOST_TEST(kernel(m.all()[1]) != kernel(m.all()[0]));
}

// Keras users' defaults (issue 46): each epoch line gives each class's validation recall, the
// history has a column per class, and a class weight above 50 is warned about once.
BOOST_AUTO_TEST_CASE(epoch_lines_give_each_class_recall) {
  const test::TempDir dir;
  jobs::TrainData d = toy(600);
  // Contact in 4 of the 600 samples, in 4 groups: No Contact's 396 make its weight about 100.
  for (std::size_t i = 0; i < d.y.size(); ++i)
    if (d.y[i] == 1 && i % 150 != 1) d.y[i] = 0;
  jobs::TrainArgs a = quiet(dir);
  a.epochs = 2;
  const fs::path log = dir.path / "out.txt";
  a.out = std::fopen(log.c_str(), "w");
  BOOST_REQUIRE(a.out);
  jobs::run_training(a, d, jobs::net_ops<Flat>());
  std::fclose(a.out);
  const std::string out = test::read_text(log);
  BOOST_TEST(out.find("warning: class weight") != std::string::npos, out);
  BOOST_TEST(out.find("for Contact (") != std::string::npos, out);
  // Once a run, however many fits.
  BOOST_TEST(out.find("warning: class weight") == out.rfind("warning: class weight"));
  // The last epoch's line and the history's last row carry the same recalls.
  const auto line_at = out.find("Epoch 2/2");
  BOOST_REQUIRE(line_at != std::string::npos);
  const std::string line = out.substr(line_at, out.find('\n', line_at) - line_at);
  BOOST_TEST(line.find(" - val_recall_no_contact: ") != std::string::npos, line);
  BOOST_TEST(line.find(" - val_recall_collision: ") != std::string::npos, line);
  std::ifstream h(dir.path / "m.history.csv");
  std::string head, row, last;
  std::getline(h, head);
  BOOST_TEST(head == "epoch;loss;accuracy;val_loss;val_accuracy;seconds;learning_rate;"
                     "val_recall_no_contact;val_recall_contact;val_recall_collision");
  while (std::getline(h, row)) last = row;
  std::vector<std::string> f;
  for (std::size_t at = 0, next; at <= last.size(); at = next + 1) {
    next = last.find(';', at);
    if (next == std::string::npos) next = last.size();
    f.push_back(last.substr(at, next - at));
  }
  BOOST_REQUIRE(f.size() == 10u);
  const double collision = std::stod(f[9]);
  BOOST_TEST(collision >= 0.0);
  BOOST_TEST(collision <= 1.0);
  char want[64];
  std::snprintf(want, sizeof want, " - val_recall_collision: %.4f", collision);
  BOOST_TEST(line.find(want) != std::string::npos, line << " vs " << want);
  // Without a weight above 50, no warning.
  const test::TempDir other;
  jobs::TrainArgs b = quiet(other);
  b.epochs = 1;
  const fs::path log2 = other.path / "out.txt";
  b.out = std::fopen(log2.c_str(), "w");
  jobs::run_training(b, toy(120), jobs::net_ops<Flat>());
  std::fclose(b.out);
  BOOST_TEST(test::read_text(log2).find("warning") == std::string::npos);
}

BOOST_AUTO_TEST_CASE(cross_validation_only_trains_no_model) {
  const test::TempDir dir;
  const jobs::TrainData d = toy(120);
  jobs::TrainArgs a = quiet(dir);
  a.cv_only = true, a.kfold = 3, a.leave_one_run_out = true;
  const nlohmann::json r = jobs::run_training(a, d, jobs::net_ops<Flat>());
  BOOST_TEST(!fs::exists(a.model));
  BOOST_TEST(r["kfold"]["k"] == 3);
  BOOST_TEST(r["kfold"]["folds"].size() == 3u);
  BOOST_TEST(r["leave_one_run_out"]["runs"] == 12); // one fold per group
  // The mean is of the folds reported.
  double sum = 0;
  for (const auto& f : r["kfold"]["folds"]) sum += f.get<double>();
  BOOST_TEST(r["kfold"]["mean"].get<double>() == sum / 3, boost::test_tools::tolerance(1e-12));
}

BOOST_AUTO_TEST_CASE(refusals_come_before_any_training) {
  const test::TempDir dir;
  jobs::TrainData d = toy(30);
  jobs::TrainArgs a = quiet(dir);
  const auto ops = jobs::net_ops<Flat>();
  auto says = [](const std::string& part) {
    return [part](const Error& e) { return std::string(e.what()).find(part) != std::string::npos; };
  };
  jobs::TrainData wrong = d;
  wrong.shape = DynShape{2, 8, 1};
  BOOST_CHECK_EXCEPTION(jobs::run_training(a, wrong, ops), Error, says("2x8x1"));
  wrong = d;
  wrong.recipe.classes = {"No Contact", "Collision"};
  BOOST_CHECK_EXCEPTION(jobs::run_training(a, wrong, ops), Error, says("2 classes"));
  // One group (a log, a run): the validation part, whole groups, would take all of it.
  wrong = d;
  std::fill(wrong.group.begin(), wrong.group.end(), 7);
  BOOST_CHECK_EXCEPTION(jobs::run_training(a, wrong, ops), Error,
                        says("toy: the validation part holds out whole groups (logs, runs or time "
                             "blocks) and took all 1 of them"));
  a.max_memory_mb = 1e-3;
  BOOST_CHECK_EXCEPTION(jobs::run_training(a, d, ops), Error, says("needs about"));
  BOOST_TEST(fs::is_empty(dir.path));
}

BOOST_AUTO_TEST_CASE(a_family_member_is_picked_by_the_data_shape_and_classes) {
  using Two = Sequential<Input<4, 4, 1>, Flatten, Dense<2>, Softmax>;
  using Wide = Sequential<Input<4, 8, 1>, Flatten, Dense<3>, Softmax>;
  const std::vector<jobs::TrainNet> nets = {jobs::train_net<Flat>("toy", "cacc::Flat"),
                                            jobs::train_net<Two>("toy", "cacc::Two"),
                                            jobs::train_net<Wide>("wide", "cacc::Wide")};
  BOOST_TEST(jobs::family_member(nets, "toy", DynShape{4, 4, 1}, 3) == &nets[0]);
  BOOST_TEST(jobs::family_member(nets, "toy", DynShape{4, 4, 1}, 2) == &nets[1]);
  BOOST_TEST(jobs::family_member(nets, "toy", DynShape{4, 8, 1}, 3) == nullptr); // Wide's name
  BOOST_TEST(jobs::family_member(nets, "toy", DynShape{4, 4, 1}, 4) == nullptr);
  BOOST_TEST(jobs::family_members(nets, "toy") ==
             "cacc::Flat (4x4x1 in, 3 out), cacc::Two (4x4x1 in, 2 out)");
}

BOOST_AUTO_TEST_CASE(a_model_files_companions_are_named_by_its_name_without_h5) {
  BOOST_TEST(jobs::model_stem("runs/m.h5") == "runs/m");
  BOOST_TEST(jobs::model_stem("m.hdf5") == "m.hdf5");
  BOOST_TEST(jobs::model_stem("m") == "m");
  BOOST_TEST(jobs::model_stem(".h5") == ".h5"); // a hidden file, not an empty name
}

BOOST_AUTO_TEST_CASE(the_default_recipe_fills_in_what_no_flag_gave) {
  static const auto shipped = [] { return std::string("shipped.h5"); };
  const jobs::DefaultRecipe recipe{
      .net = "profile", .epochs = 12, .ensemble = 5, .augment = true, .init = +shipped};
  jobs::TrainArgs a;
  a.epochs = 3;
  BOOST_TEST(recipe.apply(a, {.epochs = true}) == "profile");
  BOOST_TEST(a.epochs == 3);
  BOOST_TEST(a.ensemble == 5);
  BOOST_TEST(a.augment);
  BOOST_TEST(a.init == "shipped.h5");
  jobs::TrainArgs b;
  b.init = "mine.h5";
  recipe.apply(b, {.ensemble = true, .augment = true, .init = true});
  BOOST_TEST(b.epochs == 12);
  BOOST_TEST(b.ensemble == 1);
  BOOST_TEST(!b.augment);
  BOOST_TEST(b.init == "mine.h5");
}

// cacc-train --logs' samples: every whole-arm window of each log at its rate, the decision point
// its last sample, labelled by the class index of the logs' class set, grouped by log; the
// tensors those of the loop's representation on the same samples.
BOOST_AUTO_TEST_CASE(log_windows_are_the_loops_windows_of_each_log) {
  const auto make = [](std::uint64_t seed, std::size_t n) {
    TorqueLog l;
    l.sample_rate_hz = 100;
    l.classes = ClassSet::two;
    l.joint_ids = {1, 2, 3, 4, 5, 6};
    l.joint_names.assign(6, "j");
    Rng r(seed);
    for (std::size_t i = 0; i < n; ++i) {
      l.time_ms.push_back(std::int64_t(i) * 10);
      l.label.push_back(i >= 30 && i < 40 ? 2 : 0);
      for (int j = 0; j < 6; ++j) l.tau.push_back(r.normal() + (l.label.back() ? 3.0 * j : 0.0));
    }
    return l;
  };
  const std::vector<TorqueLog> logs{make(1, 60), make(2, 45)};
  const std::vector<std::string> paths{"a.h5", "b.h5"};
  jobs::LogWindows w;
  w.threads = 2;
  const auto d = jobs::log_windows(logs, paths, w, nullptr);
  // 60 - 9 and 45 - 9 windows of 10 samples.
  BOOST_TEST_REQUIRE(d.y.size() == 51u + 36u);
  BOOST_TEST(d.shape.str() == "1x129x13");
  BOOST_TEST((d.recipe.classes == std::vector<std::string>{"No Contact", "Collision"}));
  BOOST_TEST(d.recipe.window.length == 10);
  BOOST_TEST(d.recipe.window.lead_ms() == 90);
  BOOST_TEST((d.recipe.joint_ids == std::vector<int>{1, 2, 3, 4, 5, 6}));
  BOOST_TEST((d.recipe.preprocess.taper == dsp::Taper::window));
  // Window k of log 0 ends at sample k + 9, its decision point: Collision (index 1) on 30-39.
  for (std::size_t k = 0; k < 51; ++k) {
    BOOST_TEST(int(d.y[k]) == (k + 9 >= 30 && k + 9 < 40 ? 1 : 0), "window " << k);
    BOOST_TEST(d.group[k] == 0);
  }
  BOOST_TEST(d.group[51] == 1);
  // The tensor of log 1's window 5 (samples 5-14), computed here by the representation itself.
  auto t = dsp::make_window_tensor("profile_arm_detrend", d.recipe.preprocess, 6);
  std::vector<double> win;
  for (std::size_t j = 0; j < 6; ++j)
    for (std::size_t i = 5; i < 15; ++i) win.push_back(logs[1].at(i, j));
  std::vector<float> want(t->elems());
  t->compute(win, want.data());
  const std::size_t per = want.size();
  for (std::size_t e = 0; e < per; ++e) BOOST_TEST_REQUIRE(d.x[(51 + 5) * per + e] == want[e]);
  // Logs of another arm, or another class set, are refused naming the file.
  auto other = logs;
  other[1].joint_ids = {1, 2, 3, 4, 5, 7};
  BOOST_CHECK_EXCEPTION(jobs::log_windows(other, paths, w, nullptr), Error, [](const Error& e) {
    return std::string(e.what()) ==
           "b.h5: joints (1 2 3 4 5 7) differ from a.h5's (1 2 3 4 5 6): one model reads one arm";
  });
  other = logs;
  other[0].classes = ClassSet::three;
  BOOST_CHECK_EXCEPTION(jobs::log_windows(other, paths, w, nullptr), Error, [](const Error& e) {
    return std::string(e.what()) == "b.h5: two classes, a.h5 three (cacc-convert --classes)";
  });
  // The same rule for cacc-train's validation logs: another rate, no labels.
  TorqueLog v = logs[1];
  v.sample_rate_hz = 200;
  BOOST_TEST(test::error_of([&] { jobs::check_same_arm(v, "v.h5", logs[0], "a.h5"); }) ==
             "v.h5: sampled at 200 Hz, a.h5 at 100 Hz");
  v = logs[1], v.label.clear();
  BOOST_TEST(test::error_of([&] {
               jobs::check_same_arm(v, "v.h5", logs[0], "a.h5", "calibration");
             }) == "v.h5: no /label: calibration needs labelled logs");
  BOOST_TEST(
      test::error_of([&] { jobs::check_same_arm(logs[1], "b.h5", logs[0], "a.h5"); }).empty());
}

BOOST_AUTO_TEST_SUITE_END()
