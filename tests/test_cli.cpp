// The apps as users run them: outputs checked against PyTorch, bad input failing cleanly.
#define BOOST_TEST_MODULE cli
#include "cacc/data.hpp"
#include "cacc/image.hpp"
#include "cacc/models/profile.hpp"
#include "cacc/models/thesis.hpp"
#include "cli_common.hpp"
#include "common.hpp"
#include "tb_reader.hpp"

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include <sys/wait.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <sstream>

using namespace cacc;
using namespace cacc::test;
namespace fs = std::filesystem;

namespace {

/// d/s<seed>.h5: a simulated log.
void simulate(const TempDir& d, int seed) {
  const auto r = run("cacc-simulate --seed " + std::to_string(seed) + " --out " +
                     d / ("s" + std::to_string(seed) + ".h5"));
  BOOST_TEST_REQUIRE(r.status == 0, r.output);
}

std::string predict(const std::string& model, const std::string& input, const std::string& csv) {
  return "cacc-predict --model " + model + " --raw --input " + input + " --csv " + csv;
}

} // namespace

BOOST_AUTO_TEST_SUITE(cacc_predict)

BOOST_AUTO_TEST_CASE(raw_probabilities_match_pytorch) {
  TempDir d;
  const auto r = run(predict(test::fixture("thesis_net.model.h5"),
                             test::fixture("thesis_net.io.h5"), d / "out.csv"));
  BOOST_TEST_REQUIRE(r.status == 0, r.output);
  BOOST_TEST(r.output.find("ThesisNet") != std::string::npos);
  const auto ref = test::load_reference("thesis_net");
  std::ifstream in(d / "out.csv");
  std::string line;
  std::getline(in, line);
  BOOST_TEST(line == "path;class_id;label;p0;p1;p2");
  std::vector<float> got;
  std::size_t rows = 0;
  while (std::getline(in, line)) {
    std::stringstream ss(line);
    std::string f[6];
    for (auto& x : f) std::getline(ss, x, ';');
    BOOST_TEST(std::stoul(f[0]) == rows);
    const std::size_t best = std::stoul(f[1]);
    const float* y = ref.y.data() + rows * 3;
    BOOST_TEST(best == std::size_t(std::max_element(y, y + 3) - y));
    const char* names[] = {"No Contact", "Contact", "Collision"};
    BOOST_TEST(f[2] == names[best]);
    for (int k = 3; k < 6; ++k) got.push_back(std::stof(f[k]));
    ++rows;
  }
  BOOST_TEST(rows == ref.n);
  BOOST_TEST(test::max_abs_diff(got, ref.y) <= 1e-4f);
}

BOOST_AUTO_TEST_CASE(bad_input_fails_in_one_line_and_writes_nothing) {
  TempDir d;
  const std::string csv = d / "out.csv";
  const std::string thesis = test::fixture("thesis_net.model.h5");
  const std::string x = test::fixture("thesis_net.io.h5");
  std::ofstream(d / "junk.h5") << "junk";
  struct Case {
    std::string args, message;
  } cases[] = {
      {predict(d / "missing.h5", x, csv), "no such file"},
      {predict(d / "junk.h5", x, csv), "not a readable HDF5 file"},
      {predict(x, x, csv), "not a cacc model file"},
      {predict(test::fixture("odd_net.model.h5"), x, csv), "matches no network compiled"},
      {predict(thesis, test::fixture("odd_net.io.h5"), csv), "holds samples of 28x20x1"},
      {predict(thesis, d / "missing.h5", csv), "no such file"},
      {predict(thesis, x, csv) + " --raw-dataset /nope", "missing dataset /nope"},
      {predict(thesis, x, d / "no/such/dir/out.csv"), "cannot"},
  };
  for (const auto& c : cases) {
    const auto r = run(c.args);
    BOOST_TEST(r.status != 0, c.args);
    BOOST_TEST(lines(r.output) == 1u, c.args << " printed:\n" << r.output);
    BOOST_TEST(r.output.find(c.message) != std::string::npos, c.args << " printed: " << r.output);
    BOOST_TEST(!fs::exists(csv), c.args);
  }
  BOOST_TEST(std::distance(fs::directory_iterator(d.path), fs::directory_iterator{}) == 1);
}

/// name -> probabilities, from a cacc-predict CSV.
std::map<std::string, std::vector<float>> read_predictions(const std::string& csv) {
  std::ifstream in(csv);
  std::string line;
  std::getline(in, line);
  BOOST_TEST(line == "path;class_id;label;p0;p1;p2");
  std::map<std::string, std::vector<float>> out;
  while (std::getline(in, line)) {
    std::stringstream ss(line);
    std::string f[6];
    for (auto& x : f) std::getline(ss, x, ';');
    out[f[0]] = {std::stof(f[3]), std::stof(f[4]), std::stof(f[5])};
  }
  return out;
}

BOOST_AUTO_TEST_CASE(images_and_log_windows_give_the_same_predictions) {
  // The same windows three ways: the thesis's PNGs through OpenCV, the log through the direct
  // tensor path, and the images of the log written by cacc-spectrogram.
  TempDir d;
  const std::string log = test::fixture("log_h5py.h5"),
                    model = test::fixture("thesis_net.model.h5");
  const std::string range = " --joint 14 --start 1100 --end 1112";
  auto r = run("cacc-spectrogram --log " + log + range + " --out " + d / "img");
  BOOST_TEST_REQUIRE(r.status == 0, r.output);
  r = run("cacc-predict --model " + model + " --input " + d / "img" + " --output " + d / "p_img");
  BOOST_TEST_REQUIRE(r.status == 0, r.output);
  BOOST_TEST(r.output.find("latency: first") != std::string::npos, r.output);
  r = run("cacc-predict --model " + model + " --input " + log + range + " --output " + d / "p_log");
  BOOST_TEST_REQUIRE(r.status == 0, r.output);
  BOOST_TEST(r.output.find("accuracy: ") != std::string::npos, r.output); // the log is labelled
  const auto a = read_predictions(d / "p_img/predictions.csv");
  const auto b = read_predictions(d / "p_log/predictions.csv");
  BOOST_TEST_REQUIRE(a.size() == 12u);
  BOOST_TEST_REQUIRE(b.size() == 12u);
  for (const auto& [name, p] : a) {
    BOOST_TEST_REQUIRE(b.count(name) == 1u, name);
    for (int k = 0; k < 3; ++k) BOOST_TEST(std::abs(p[k] - b.at(name)[k]) <= 1e-4f, name);
    const cv::Mat shown = cv::imread(d / ("p_img/images/" + name));
    BOOST_TEST(shown.cols == 573);
    BOOST_TEST(shown.rows == 420);
  }
  const cv::Mat timeline = cv::imread(d / "p_log/timeline.png");
  BOOST_TEST(timeline.cols == 1600);
  BOOST_TEST(fs::exists(d / "p_log/summary.txt"));
}

BOOST_AUTO_TEST_CASE(bad_images_and_logs_fail_in_one_line_and_leave_nothing) {
  TempDir d;
  const std::string log = test::fixture("log_h5py.h5"),
                    model = test::fixture("thesis_net.model.h5");
  fs::create_directories(d / "empty");
  fs::create_directories(d / "bad");
  BOOST_TEST_REQUIRE(run("cacc-spectrogram --log " + log +
                         " --joint 14 --start 1100 --end 1102 "
                         "--out " +
                         d / "bad")
                         .status == 0);
  std::ofstream(d / "bad/window_tau_ext_14_spec_1200.png") << "not a png";
  struct Case {
    std::string args, message;
  } cases[] = {
      {"--input " + d / "empty", "no PNG images"},
      {"--input " + d / "bad", "window_tau_ext_14_spec_1200.png: not a readable image"},
      {"--input " + d / "nothing", "no such file"},
      {"--input " + log + " --joint 9 --start 1100 --end 1101", "no joint 9"},
      {"--input " + log + " --joint 14 --start 900 --end 1101", "outside"},
      {"--input " + log + " --joint 14 --end 1101", "--start is missing"},
      {"--model " + test::fixture("odd_net.model.h5") + " --input " + d / "bad",
       "matches no network"},
      {"--model " + std::string(CACC_SOURCE_DIR) + "/models/default.h5 --input " + d / "bad",
       "images are the thesis's representation"},
  };
  for (const auto& c : cases) {
    const std::string args =
        c.args.rfind("--model", 0) == 0 ? c.args : "--model " + model + " " + c.args;
    const auto r = run("cacc-predict " + args + " --output " + d / "out" + " < /dev/null");
    BOOST_TEST(r.status != 0, c.args);
    BOOST_TEST(lines(r.output) == 1u, c.args << " printed:\n" << r.output);
    BOOST_TEST(r.output.find(c.message) != std::string::npos, c.args << " printed: " << r.output);
    BOOST_TEST(!fs::exists(d / "out"), c.args);
  }
}

BOOST_AUTO_TEST_CASE(unknown_flag_and_help) {
  BOOST_TEST(run("cacc-predict --no-such-flag").status != 0);
  const auto h = run("cacc-predict --help");
  BOOST_TEST(h.status == 0);
  BOOST_TEST(h.output.find("--model") != std::string::npos);
}

BOOST_AUTO_TEST_SUITE_END()

BOOST_AUTO_TEST_SUITE(cacc_spectrogram)

BOOST_AUTO_TEST_CASE(images_equal_the_thesis_code_on_the_same_log) {
  TempDir d;
  const std::string log = test::fixture("log_h5py.h5");
  for (const char* range : {"--start 1100 --end 1103", "--start 1310 --end 1311"}) {
    const auto r =
        run("cacc-spectrogram --log " + log + " --joint 14 " + range + " --out " + d / "out");
    BOOST_TEST_REQUIRE(r.status == 0, r.output);
  }
  for (int ms : {1100, 1101, 1102, 1310}) {
    const std::string name = "window_tau_ext_14_spec_" + std::to_string(ms) + ".png";
    const cv::Mat want =
        cv::imread(test::fixture("spec_from_log/joint14_ms" + std::to_string(ms) + ".png"),
                   cv::IMREAD_UNCHANGED);
    const cv::Mat got = cv::imread(d / ("out/" + name), cv::IMREAD_UNCHANGED);
    BOOST_TEST_REQUIRE(got.size() == want.size(), name);
    BOOST_TEST_REQUIRE(got.type() == want.type(), name);
    cv::Mat diff;
    cv::absdiff(got, want, diff);
    const double off = double(cv::countNonZero(diff.reshape(1) > 1)) / double(diff.total() * 4);
    BOOST_TEST(off <= 0.001, name << ": " << off * 100 << "% of values off by more than 1");
  }
}

BOOST_AUTO_TEST_CASE(bad_requests_fail_in_one_line) {
  TempDir d;
  const std::string log = test::fixture("log_h5py.h5");
  struct Case {
    std::string args, message;
  } cases[] = {
      {"--log " + log + " --joint 9 --start 1100 --end 1101", "no joint 9"},
      {"--log " + log + " --joint 14 --start 1000 --end 1101", "outside the log"},
      {"--log " + log + " --joint 14 --start 1200 --end 1100", "--end must be after --start"},
      {"--log " + d / "none.h5" + " --joint 14 --start 1100 --end 1101", "no such file"},
      {"--log " + log + " --signal /nope --joint 14 --start 1100 --end 1101",
       "missing dataset /nope"},
  };
  for (const auto& c : cases) {
    const auto r = run("cacc-spectrogram " + c.args + " --out " + d / "out");
    BOOST_TEST(r.status != 0, c.args);
    BOOST_TEST(lines(r.output) == 1u, r.output);
    BOOST_TEST(r.output.find(c.message) != std::string::npos, r.output);
    BOOST_TEST(!fs::exists(d / "out"), c.args);
  }
}

BOOST_AUTO_TEST_SUITE_END()

BOOST_AUTO_TEST_SUITE(simulate_and_dataset)

BOOST_AUTO_TEST_CASE(simulate_is_deterministic_and_draws_its_log) {
  TempDir d;
  for (const char* name : {"a.h5", "b.h5"}) {
    const auto r = run("cacc-simulate --seed 5 --out " + d / name +
                       (name[0] == 'a' ? " --plot " + d / "a.png" : ""));
    BOOST_TEST_REQUIRE(r.status == 0, r.output);
  }
  const auto a = io::read_log(d / "a.h5"), b = io::read_log(d / "b.h5");
  BOOST_TEST(a.tau == b.tau);
  BOOST_TEST(a.joints() == 7u);
  const cv::Mat plot = cv::imread(d / "a.png");
  BOOST_TEST(plot.cols == 1600);
  BOOST_TEST(run("cacc-simulate --out " + d / "c.h5").status != 0); // --seed is required
}

BOOST_AUTO_TEST_CASE(dataset_formats_agree_and_splits_do_not_leak) {
  TempDir d;
  for (int s : {1, 2, 3}) simulate(d, s);
  const std::string logs = " --logs " + d / "s1.h5" + " " + d / "s2.h5" + " " + d / "s3.h5";
  const std::string opts = " --joints 2 4 --stride 25 --block-ms 1000 --test-fraction 0.3 --seed 4";
  auto r = run("cacc-dataset" + logs + opts + " --out " + d / "thesis");
  BOOST_TEST_REQUIRE(r.status == 0, r.output);
  r = run("cacc-dataset" + logs + opts + " --out " + d / "t.h5");
  BOOST_TEST_REQUIRE(r.status == 0, r.output);

  const auto train = data::read_thesis_dataset(d / "thesis", "Train");
  const auto test = data::read_thesis_dataset(d / "thesis", "Test", false);
  const auto h5 = data::read_tensor_dataset(d / "t.h5");
  BOOST_TEST(h5.size() == train.samples.size() + test.samples.size());
  BOOST_TEST(h5.class_names.size() == 3u);
  // The same windows in the same order: Train rows, then Test rows, of the h5 match the CSVs,
  // and the h5 tensors equal the images' preprocessing.
  std::size_t ti = 0, si = 0, checked = 0;
  for (std::size_t i = 0; i < h5.size(); ++i) {
    const auto& s = h5.split[i] == 0 ? train.samples[ti++] : test.samples[si++];
    BOOST_TEST(int(h5.y[i]) == s.class_id);
    BOOST_TEST(s.window.joint == h5.joint[i]);
    BOOST_TEST(s.window.ms == h5.ms[i]);
    if (i % 97 == 0) {
      std::vector<float> x(h5.shape.size());
      image::preprocess(image::load_rgb(s.path), {}, x);
      BOOST_TEST(std::equal(x.begin(), x.end(), h5.x.begin() + std::ptrdiff_t(i * x.size())),
                 s.path);
      ++checked;
    }
  }
  BOOST_TEST(checked > 3u);
  // No sample on both sides: Train and Test windows of one log are at least a window apart.
  for (std::size_t i = 0; i < h5.size(); ++i)
    for (std::size_t j = 0; j < h5.size(); ++j)
      if (h5.split[i] == 0 && h5.split[j] == 1 && h5.log[i] == h5.log[j])
        BOOST_TEST_REQUIRE(std::abs(h5.ms[i] - h5.ms[j]) >= 100);
}

BOOST_AUTO_TEST_CASE(dataset_refuses_clearly) {
  TempDir d;
  BOOST_TEST_REQUIRE(run("cacc-simulate --seed 1 --out " + d / "s1.h5").status == 0);
  std::ofstream(d / "exists.h5") << "x";
  auto unlabelled = io::read_log(d / "s1.h5");
  unlabelled.label.clear();
  io::write_log(d / "unlabelled.h5", unlabelled);
  struct Case {
    std::string args, message;
  } cases[] = {
      {"--logs " + d / "s1.h5" + " --out " + d / "exists.h5", "exists (use --force"},
      {"--logs " + d / "s1.h5" + " --joints 42 --out " + d / "o.h5", "no joint 42"},
      {"--logs " + d / "none.h5" + " --out " + d / "o.h5", "no such file"},
      {"--logs " + d / "unlabelled.h5" + " --out " + d / "o.h5", "has no /label"},
      {"--logs " + d / "s1.h5" + " --test-fraction 1.2 --out " + d / "o.h5", "fractions"},
  };
  for (const auto& c : cases) {
    const auto r = run("cacc-dataset " + c.args);
    BOOST_TEST(r.status != 0, c.args);
    BOOST_TEST(r.output.find(c.message) != std::string::npos, c.args << ": " << r.output);
    BOOST_TEST(!fs::exists(d / "o.h5"));
  }
}

BOOST_AUTO_TEST_SUITE_END()

BOOST_AUTO_TEST_SUITE(train_and_evaluate)

BOOST_AUTO_TEST_CASE(trains_saves_and_evaluates) {
  TempDir d;
  for (int s : {1, 2}) simulate(d, s);
  BOOST_TEST_REQUIRE(run("cacc-dataset --logs " + d / "s1.h5" + " " + d / "s2.h5" +
                         " --joints 2 --stride 20 --max-per-class 60 --test-fraction 0.3 --out " +
                         d / "ds.h5")
                         .status == 0);
  // The thesis framework's spelling of the optimiser flag works.
  const auto r = run("cacc-train --dataset " + d / "ds.h5" + " --model " + d / "m.h5" +
                     " --epochs 2 --patience 0 --inner_optimiser sgd --momentum 0.9 --seed 3");
  BOOST_TEST_REQUIRE(r.status == 0, r.output);
  BOOST_TEST(r.output.find("Epoch 2/2") != std::string::npos);
  const auto m = io::load_model(d / "m.h5", models::ThesisNet::topology());
  BOOST_TEST(m.info.metadata.at("preprocess") == "size=32;clahe=1;clip_limit=40;tiles=8");
  BOOST_TEST(m.info.metadata.at("trained_with").find("--inner_optimiser sgd") != std::string::npos);
  std::ifstream hist(d / "m.history.csv");
  std::string line;
  int rows = 0;
  while (std::getline(hist, line)) ++rows;
  BOOST_TEST(rows == 3); // header and two epochs
  BOOST_TEST(fs::exists(d / "m.history.png"));

  // TensorBoard runs: the model's train/validation and one pair per fold; the logged scalars are
  // the history's (docs/logging.md).
  const auto t = run("cacc-train --dataset " + d / "ds.h5" + " --model " + d / "m2.h5" +
                     " --epochs 2 --patience 0 --kfold 2 --seed 3 --log-dir " + d / "logs");
  BOOST_TEST_REQUIRE(t.status == 0, t.output);
  std::ifstream h2(d / "logs/history.csv");
  std::getline(h2, line);
  std::vector<std::vector<double>> rows2;
  while (std::getline(h2, line)) {
    std::vector<double> v;
    std::stringstream ss(line);
    for (std::string x; std::getline(ss, x, ';');) v.push_back(std::stod(x));
    rows2.push_back(v); // epoch;loss;accuracy;val_loss;val_accuracy;seconds;learning_rate
  }
  BOOST_TEST_REQUIRE(rows2.size() == 2u);
  auto scalars = [&](const std::string& run_dir, const std::string& tag) {
    std::vector<std::pair<std::int64_t, float>> v;
    for (const auto& e : read_run(d / run_dir))
      if (e.tag == tag) v.push_back({e.step, e.value});
    return v;
  };
  const auto loss = scalars("logs/train", "epoch_loss");
  const auto vacc = scalars("logs/validation", "epoch_accuracy");
  BOOST_TEST_REQUIRE(loss.size() == 2u);
  BOOST_TEST_REQUIRE(vacc.size() == 2u);
  for (std::size_t e = 0; e < 2; ++e) {
    BOOST_TEST(loss[e].first == std::int64_t(e));
    BOOST_TEST(std::abs(loss[e].second - rows2[e][1]) < 1e-5 * std::max(1.0, rows2[e][1]));
    BOOST_TEST(std::abs(vacc[e].second - rows2[e][4]) < 1e-6);
  }
  BOOST_TEST(scalars("logs/train", "epoch_learning_rate").size() == 2u);
  for (const char* run_dir : {"logs/fold_1/train", "logs/fold_2/validation"})
    BOOST_TEST(scalars(run_dir, "epoch_accuracy").size() == 2u, run_dir);

  // cacc-evaluate's accuracy line equals the accuracy of the model's own predictions.
  const auto e = run("cacc-evaluate --model " + d / "m.h5" + " --dataset " + d / "ds.h5" +
                     " --split Test --out " + d / "ev");
  BOOST_TEST_REQUIRE(e.status == 0, e.output);
  const auto last = e.output.substr(e.output.rfind("accuracy: "));
  const auto ds = data::read_tensor_dataset(d / "ds.h5");
  auto net = make_network<models::ThesisNet>(m.weights);
  std::size_t n = 0, ok = 0;
  for (std::size_t i = 0; i < ds.size(); ++i) {
    if (ds.split[i] != 1) continue;
    float p[3];
    net->forward(std::span<const float, 3072>(ds.x.data() + i * 3072, 3072), p);
    ok += std::size_t(std::max_element(p, p + 3) - p) == ds.y[i], ++n;
  }
  char want[32];
  std::snprintf(want, sizeof want, "accuracy: %.4f\n", double(ok) / double(n));
  BOOST_TEST(last == want);
  BOOST_TEST(fs::exists(d / "ev/report.txt"));
  BOOST_TEST(fs::exists(d / "ev/confusion.png"));

  // Interrupted after 1 of 2 epochs and resumed: it continues with epoch 2 and ends with the
  // very weights of an uninterrupted 2-epoch run.
  const std::string base = "cacc-train --dataset " + d / "ds.h5" + " --patience 0 --seed 4";
  const std::string ck = " --checkpoint " + d / "ck.h5";
  BOOST_TEST_REQUIRE(run(base + ck + " --epochs 1 --model " + d / "half.h5").status == 0);
  const auto resumed = run(base + ck + " --epochs 2 --resume --model " + d / "resumed.h5");
  BOOST_TEST_REQUIRE(resumed.status == 0, resumed.output);
  BOOST_TEST(resumed.output.find("Epoch 1/2") == std::string::npos);
  BOOST_TEST(resumed.output.find("Epoch 2/2") != std::string::npos);
  BOOST_TEST_REQUIRE(run(base + " --epochs 2 --model " + d / "whole.h5").status == 0);
  const auto topo = models::ThesisNet::topology();
  const auto a = io::load_model(d / "resumed.h5", topo), b = io::load_model(d / "whole.h5", topo);
  std::size_t arrays = 0, differ = 0;
  for (std::size_t l = 0; l < a.weights.layers.size(); ++l)
    for (std::size_t k = 0; k < a.weights.layers[l].arrays.size(); ++k)
      ++arrays, differ += a.weights.layers[l].arrays[k] != b.weights.layers[l].arrays[k];
  BOOST_TEST(arrays == 44u);
  BOOST_TEST(differ == 0u);
  BOOST_TEST(
      run("cacc-train --dataset " + d / "ds.h5" + " --model " + d / "x.h5" + " --resume").status !=
      0);
}

BOOST_AUTO_TEST_CASE(bad_requests_fail_and_leave_nothing) {
  TempDir d;
  std::ofstream(d / "m.h5") << "previous";
  struct Case {
    std::string cmd, message;
  } cases[] = {
      {"cacc-train --dataset " + d / "nope" + " --model " + d / "m.h5", "cannot open"},
      {"cacc-train --dataset " + test::fixture("thesis_net.io.h5") + " --model " + d / "m.h5",
       "not a cacc tensor dataset"},
      {"cacc-train --dataset x --model " + d / "m.h5" + " --inner-optimiser adagrad", "adagrad"},
      {"cacc-evaluate --model " + test::fixture("odd_net.model.h5") + " --dataset x",
       "matches no network"},
      {"cacc-evaluate --model " + d / "m.h5" + " --dataset x", "not a readable HDF5 file"},
  };
  for (const auto& c : cases) {
    const auto r = run(c.cmd);
    BOOST_TEST(r.status != 0, c.cmd);
    BOOST_TEST(r.output.find(c.message) != std::string::npos, c.cmd << ": " << r.output);
  }
  std::ifstream in(d / "m.h5");
  std::string s;
  std::getline(in, s);
  BOOST_TEST(s == "previous");
}

BOOST_AUTO_TEST_SUITE_END()

BOOST_AUTO_TEST_SUITE(profile_net)

// ProfileNet end to end: profiles from images equal profiles from logs, so a model trained on a
// thesis-format directory scores the same on the HDF5 profiles of the same windows, and it runs
// in the real-time loop on every joint every tick.
BOOST_AUTO_TEST_CASE(profile_net_trains_on_images_and_runs_on_logs) {
  TempDir d;
  for (int s : {1, 2}) simulate(d, s);
  const std::string logs = " --logs " + d / "s1.h5" + " " + d / "s2.h5";
  const std::string opts =
      " --joints 2 4 --stride 20 --max-per-class 60 --test-fraction 0.3 --seed 4";
  auto r = run("cacc-dataset" + logs + opts + " --out " + d / "img");
  BOOST_TEST_REQUIRE(r.status == 0, r.output);
  r = run("cacc-dataset" + logs + opts + " --representation profile --out " + d / "p.h5");
  BOOST_TEST_REQUIRE(r.status == 0, r.output);
  const auto h5 = data::read_tensor_dataset(d / "p.h5");
  BOOST_TEST(h5.representation == "profile");
  BOOST_TEST((h5.shape == DynShape{1, 129, 2}));
  const auto train = data::read_thesis_dataset(d / "img", "Train");
  const auto test = data::read_thesis_dataset(d / "img", "Test", false);
  data::Dataset both; // the images in the h5's order (its Train and Test rows interleave)
  std::size_t ti = 0, si = 0;
  for (std::size_t i = 0; i < h5.size(); ++i)
    both.samples.push_back(h5.split[i] == 0 ? train.samples.at(ti++) : test.samples.at(si++));
  const auto from_images = image::load_profiles(both, {false, true});
  BOOST_TEST_REQUIRE(from_images.size() == h5.x.size());
  BOOST_TEST(from_images == h5.x);

  r = run("cacc-train --dataset " + d / "img" + " --net profile --model " + d / "pm.h5" +
          " --epochs 3 --patience 0 --augment --seed 2");
  BOOST_TEST_REQUIRE(r.status == 0, r.output);
  BOOST_TEST(r.output.find("spectrum profiles of") != std::string::npos, r.output);
  const auto m = io::load_model(d / "pm.h5", models::ProfileNet::topology());
  BOOST_TEST(m.info.metadata.at("representation") == "profile");
  const auto on_h5 = run("cacc-evaluate --model " + d / "pm.h5" + " --dataset " + d / "p.h5" +
                         " --split Test --out " + d / "e1");
  const auto on_img = run("cacc-evaluate --model " + d / "pm.h5" + " --dataset " + d / "img" +
                          " --split Test --out " + d / "e2");
  BOOST_TEST_REQUIRE(on_h5.status == 0, on_h5.output);
  BOOST_TEST_REQUIRE(on_img.status == 0, on_img.output);
  const auto acc = [](const std::string& o) { return o.substr(o.rfind("accuracy: ")); };
  BOOST_TEST(acc(on_h5.output) == acc(on_img.output));
  const auto pi = run("cacc-predict --model " + d / "pm.h5" + " --input " + d / "img" +
                      " --split Test --output " + d / "pred");
  BOOST_TEST(pi.status == 0, pi.output);
  BOOST_TEST(pi.output.find("(ProfileNet)") != std::string::npos, pi.output);

  // Leave-one-joint-out: one fold per joint, reported beside the grouped folds.
  r = run("cacc-train --dataset " + d / "p.h5" +
          " --net profile --cv-only --kfold 2 --leave-one-joint-out --epochs 2 --seed 2");
  BOOST_TEST_REQUIRE(r.status == 0, r.output);
  BOOST_TEST(r.output.find("fold 1/2 (joint 2): val_accuracy") != std::string::npos, r.output);
  BOOST_TEST(r.output.find("leave-one-joint-out (2 joints): val_accuracy") != std::string::npos);
  BOOST_TEST(r.output.find("kfold 2 (grouped folds): val_accuracy") != std::string::npos);

  const auto rp = run("cacc-replay --log " + d / "s1.h5" + " --model " + d / "pm.h5" +
                      " --start 5000 --end 8000");
  BOOST_TEST_REQUIRE(rp.status == 0, rp.output);
  for (const char* k : {"network=ProfileNet", "schedule=all-joints", "heap_allocations_in_loop=0\n",
                        "window_accuracy="})
    BOOST_TEST(rp.output.find(k) != std::string::npos, k << " not in\n" << rp.output);

  // A thesis-image model's tensors do not fit ProfileNet, nor the other way round.
  BOOST_TEST_REQUIRE(run("cacc-dataset" + logs + opts + " --out " + d / "t.h5").status == 0);
  const auto bad = run("cacc-train --dataset " + d / "t.h5" + " --net profile --model " +
                       d / "x.h5" + " --epochs 1");
  BOOST_TEST(bad.status != 0);
  BOOST_TEST(bad.output.find("samples are 32x32x3, the network takes 1x129x2") != std::string::npos,
             bad.output);
  const auto bad2 = run("cacc-evaluate --model " + d / "pm.h5" + " --dataset " + d / "t.h5" +
                        " --out " + d / "e3");
  BOOST_TEST(bad2.status != 0);
  BOOST_TEST(!fs::exists(d / "x.h5"));
}

// The whole arm in one window: cacc-dataset cuts one per decision point (all joints, the arm's
// label), ProfileArmNet trains on it, and the real-time loop classifies the arm every tick.
BOOST_AUTO_TEST_CASE(profile_arm_net_sees_the_whole_arm) {
  TempDir d;
  for (int s : {1, 2}) simulate(d, s);
  const std::string logs = " --logs " + d / "s1.h5" + " " + d / "s2.h5";
  const std::string opts = " --stride 10 --max-per-class 80 --test-fraction 0.3 --seed 4";
  auto r = run("cacc-dataset" + logs + opts + " --representation profile_arm --out " + d / "a.h5");
  BOOST_TEST_REQUIRE(r.status == 0, r.output);
  const auto h5 = data::read_tensor_dataset(d / "a.h5");
  BOOST_TEST(h5.representation == "profile_arm");
  BOOST_TEST((h5.shape == DynShape{1, 129, 8}));
  BOOST_TEST(h5.size() <= 6 * 80u); // 3 classes, 2 splits: at most 80 windows each
  BOOST_TEST(std::all_of(h5.joint.begin(), h5.joint.end(), [](int j) { return j == -1; }));
  for (std::size_t i = 1; i < h5.size(); ++i) // one window per decision point
    BOOST_TEST_REQUIRE(!(h5.log[i] == h5.log[i - 1] && h5.ms[i] == h5.ms[i - 1]));
  const auto by_link = run("cacc-dataset" + logs + opts +
                           " --representation profile_arm --label-by-link --out " + d / "b.h5");
  BOOST_TEST(by_link.status != 0);
  BOOST_TEST(by_link.output.find("whole-arm window") != std::string::npos, by_link.output);
  BOOST_TEST(!fs::exists(d / "b.h5"));

  r = run("cacc-train --dataset " + d / "a.h5" + " --net profile_arm --model " + d / "am.h5" +
          " --epochs 2 --patience 0 --augment --seed 2");
  BOOST_TEST_REQUIRE(r.status == 0, r.output);
  const auto m = io::load_model(d / "am.h5", models::ProfileArmNet::topology());
  BOOST_TEST(m.info.metadata.at("representation") == "profile_arm");
  const auto wrong = run("cacc-train --dataset " + d / "a.h5" + " --net profile --model " +
                         d / "x.h5" + " --epochs 1");
  BOOST_TEST(wrong.status != 0);
  BOOST_TEST(wrong.output.find("samples are 1x129x8, the network takes 1x129x2") !=
                 std::string::npos,
             wrong.output);
  const auto ev = run("cacc-evaluate --model " + d / "am.h5" + " --dataset " + d / "a.h5" +
                      " --split Test --out " + d / "e");
  BOOST_TEST(ev.status == 0, ev.output);
  const auto pr = run("cacc-predict --model " + d / "am.h5" + " --input " + d / "s1.h5" +
                      " --joint 1 --start 5000 --end 5100 --output " + d / "p");
  BOOST_TEST(pr.status != 0);
  BOOST_TEST(pr.output.find("one joint per run") != std::string::npos, pr.output);

  const auto rp = run("cacc-replay --log " + d / "s1.h5" + " --model " + d / "am.h5" +
                      " --start 5000 --end 8000");
  BOOST_TEST_REQUIRE(rp.status == 0, rp.output);
  for (const char* k : {"network=ProfileArmNet", "schedule=whole-arm",
                        "heap_allocations_in_loop=0\n", "window_accuracy=", "\ncollisions="})
    BOOST_TEST(rp.output.find(k) != std::string::npos, k << " not in\n" << rp.output);
  const auto rr = run("cacc-replay --log " + d / "s1.h5" + " --model " + d / "am.h5" +
                      " --schedule all-joints --start 5000 --end 6000");
  BOOST_TEST(rr.status != 0);
  BOOST_TEST(rr.output.find("does not suit ProfileArmNet") != std::string::npos, rr.output);
  BOOST_TEST(!fs::exists(d / "x.h5"));

  // Each joint's detrended level beside its absolute one: ProfileArmDetrendNet, the same way
  // through, and exported for a control loop with its representation.
  r = run("cacc-dataset" + logs + opts + " --representation profile_arm_detrend --out " +
          d / "c.h5");
  BOOST_TEST_REQUIRE(r.status == 0, r.output);
  const auto dt = data::read_tensor_dataset(d / "c.h5");
  BOOST_TEST(dt.representation == "profile_arm_detrend");
  BOOST_TEST((dt.shape == DynShape{1, 129, 15}));
  BOOST_TEST(dt.size() == h5.size()); // the same windows
  r = run("cacc-train --dataset " + d / "c.h5" + " --net profile_arm_detrend --model " +
          d / "cm.h5" + " --epochs 1 --patience 0 --augment --seed 2");
  BOOST_TEST_REQUIRE(r.status == 0, r.output);
  const auto rd = run("cacc-replay --log " + d / "s1.h5" + " --model " + d / "cm.h5" +
                      " --start 5000 --end 6000");
  BOOST_TEST_REQUIRE(rd.status == 0, rd.output);
  for (const char* k :
       {"network=ProfileArmDetrendNet", "schedule=whole-arm", "heap_allocations_in_loop=0\n"})
    BOOST_TEST(rd.output.find(k) != std::string::npos, k << " not in\n" << rd.output);
  r = run("cacc-export --model " + d / "cm.h5" + " --out " + d / "cm.hpp");
  BOOST_TEST_REQUIRE(r.status == 0, r.output);
  std::ifstream hpp(d / "cm.hpp");
  const std::string header{std::istreambuf_iterator<char>(hpp), {}};
  for (const char* k :
       {"cacc::models::ProfileArmDetrendNet", "cacc::dsp::repr::ProfileArm<7, true>"})
    BOOST_TEST(header.find(k) != std::string::npos, k);
}

BOOST_AUTO_TEST_SUITE_END()

BOOST_AUTO_TEST_SUITE(cacc_threshold)

BOOST_AUTO_TEST_CASE(reproduces_the_thesis_table_on_its_images, *test::needs_thesis_data()) {
  const auto r =
      run("cacc-threshold --dataset " + std::string(CACC_THESIS_DATA) + " --split Train");
  BOOST_TEST_REQUIRE(r.status == 0, r.output);
  // The thesis's Table 3.2 averages, which its own grayscale.py reproduces on these images.
  for (const char* want : {"pixel 1 average accuracy: 49.2 %", "pixel 2 average accuracy: 44.8 %",
                           "pixel 3 average accuracy: 68.7 %"})
    BOOST_TEST(r.output.find(want) != std::string::npos, want << " not in\n" << r.output);
}

BOOST_AUTO_TEST_CASE(refuses_what_it_cannot_read) {
  TempDir d;
  fs::create_directories(d / "ds/Train/0");
  std::ofstream(d / "ds/labels.csv") << "ClassId;Label\n0;No Contact\n1;Contact\n2;Collision\n";
  std::ofstream(d / "ds/Train.csv") << "Width;Height;ClassId;Path\n573;420;0;Train/0/a.png\n";
  std::ofstream(d / "ds/Train/0/a.png") << "junk";
  auto r = run("cacc-threshold --dataset " + d / "ds");
  BOOST_TEST(r.status != 0);
  BOOST_TEST(r.output.find("a.png: not a readable image") != std::string::npos, r.output);
  r = run("cacc-threshold --dataset " + d / "ds" + " --split Test");
  BOOST_TEST(r.status != 0);
  BOOST_TEST(r.output.find("Test.csv: cannot open") != std::string::npos, r.output);
}

BOOST_AUTO_TEST_SUITE_END()

BOOST_AUTO_TEST_SUITE(cacc_baseline)

BOOST_AUTO_TEST_CASE(scores_thresholds_and_a_model_side_by_side) {
  TempDir d;
  for (int s : {7, 8}) simulate(d, s);
  auto r =
      run("cacc-baseline --train-logs " + d / "s7.h5" + " --test-logs " + d / "s8.h5" +
          " --model " + test::fixture("thesis_net.model.h5") + " --stride 50 --out " + d / "bl");
  BOOST_TEST_REQUIRE(r.status == 0, r.output);
  for (const char* m :
       {"observer, constant threshold", "observer, time-varying thr.", "CNN thesis_net.model.h5"})
    BOOST_TEST(r.output.find(m) != std::string::npos, m << " not in\n" << r.output);
  BOOST_TEST(fs::exists(d / "bl/report.txt"));
  r = run("cacc-baseline --train-logs " + d / "s7.h5" + " --test-logs " + d / "none.h5");
  BOOST_TEST(r.status != 0);
  BOOST_TEST(lines(r.output) == 1u, r.output);
}

BOOST_AUTO_TEST_SUITE_END()

BOOST_AUTO_TEST_SUITE(shipped_model)

BOOST_AUTO_TEST_CASE(classifies_freshly_simulated_logs_it_never_saw) {
  // docs/default-model.md: trained on simulated seeds 1001-1012; these seeds are new to it.
  TempDir d;
  for (int s : {3001, 3002}) simulate(d, s);
  const std::string model = std::string(CACC_SOURCE_DIR) + "/models/default.h5";
  auto r = run("cacc-dataset --logs " + d / "s3001.h5" + " " + d / "s3002.h5" + " --out " +
               d / "fresh.h5" +
               " --representation fixed_db --split-by log --test-fraction 0 "
               "--max-per-class 2000 --stride 2");
  BOOST_TEST_REQUIRE(r.status == 0, r.output);
  r = run("cacc-evaluate --model " + model + " --dataset " + d / "fresh.h5" +
          " --split Train --out " + d / "eval");
  BOOST_TEST_REQUIRE(r.status == 0, r.output);
  const auto at = r.output.rfind("accuracy: ");
  BOOST_TEST_REQUIRE(at != std::string::npos);
  const double acc = std::stod(r.output.substr(at + 10));
  BOOST_TEST(acc >= CACC_DEFAULT_MODEL_MIN_ACCURACY, "accuracy " << acc);
}

BOOST_AUTO_TEST_CASE(predict_without_arguments_runs_the_main_job) {
  TempDir d;
  const auto r =
      run("sh -c 'cd " + d.path.string() + " && " + CACC_BIN_DIR + "/cacc-predict --stride 20'");
  BOOST_TEST_REQUIRE(r.status == 0, r.output);
  BOOST_TEST(r.output.find("built-in sample log") != std::string::npos, r.output);
  for (const char* f :
       {"predictions/predictions.csv", "predictions/timeline.png", "predictions/summary.txt"})
    BOOST_TEST(fs::exists(d.path / f), f);
}

BOOST_AUTO_TEST_SUITE_END()

BOOST_AUTO_TEST_SUITE(cacc_replay)

BOOST_AUTO_TEST_CASE(reports_every_key_and_allocates_nothing_in_the_loop) {
  TempDir d;
  BOOST_TEST_REQUIRE(run("cacc-simulate --seed 9 --out " + d / "s.h5").status == 0);
  // Three seconds around the log's collision (the whole log is slow in the sanitizer build).
  std::int64_t onset = 0;
  for (const auto& e : io::read_log(d / "s.h5").events)
    if (e.cls == 2) onset = e.start_ms;
  BOOST_TEST_REQUIRE(onset > 2000);
  BOOST_TEST_REQUIRE(run("cacc-simulate --seed 10 --out " + d / "fit.h5").status == 0);
  const auto r = run("cacc-replay --log " + d / "s.h5" + " --start " +
                     std::to_string(onset - 2000) + " --end " + std::to_string(onset + 1000) +
                     " --baseline-train-logs " + d / "fit.h5" + " --trace " + d / "trace.csv");
  BOOST_TEST_REQUIRE(r.status == 0, r.output);
  for (const char* k :
       {"tick_latency_us p50=", "deadline_misses=", "heap_allocations_in_loop=0\n",
        "detection_delay_ms median=", "collision_recall=", "false_alarms_per_min=",
        "window_accuracy=", "baseline_detection_delay_ms median=", "baseline_collision_recall=",
        "baseline_false_alarms_per_min=", "method=observer_time_varying"})
    BOOST_TEST(r.output.find(k) != std::string::npos, k << " not in\n" << r.output);
  BOOST_TEST(r.output.find(" ticks=3000 ") != std::string::npos, r.output); // the range only

  // The detection lines, recomputed from the per-tick trace: the one collision's delay is the
  // first Collision state from its onset on (within the collision + 200 ms), for both detectors.
  std::ifstream tr(d / "trace.csv");
  std::string line;
  std::getline(tr, line);
  BOOST_TEST(line == "time_ms;label;state;joint;class;p_collision;baseline_state");
  std::vector<std::vector<std::string>> rows;
  while (std::getline(tr, line)) {
    std::vector<std::string> f;
    std::stringstream ss(line);
    for (std::string x; std::getline(ss, x, ';');) f.push_back(x);
    if (line.back() == ';') f.push_back("");
    rows.push_back(f);
  }
  BOOST_TEST_REQUIRE(rows.size() == 3000u);
  auto delay_of = [&](std::size_t col) {
    std::size_t i = 0;
    while (!(std::stoi(rows[i][1]) & 2)) ++i;
    std::size_t e = i;
    while (e < rows.size() && (std::stoi(rows[e][1]) & 2)) ++e;
    for (std::size_t k = i; k < std::min(rows.size(), e + 200); ++k)
      if (rows[k][col] == "2")
        return std::to_string(std::stoll(rows[k][0]) - std::stoll(rows[i][0]));
    return std::string("nan");
  };
  const std::string net = delay_of(2), base = delay_of(6);
  BOOST_TEST(r.output.find("\ndetection_delay_ms median=" + net + (net == "nan" ? "" : ".0")) !=
                 std::string::npos,
             net << " vs\n"
                 << r.output);
  BOOST_TEST(r.output.find("baseline_detection_delay_ms median=" + base +
                           (base == "nan" ? "" : ".0")) != std::string::npos,
             base << " vs\n"
                  << r.output);
  BOOST_TEST(r.output.find(std::string("\ncollision_recall=") + (net == "nan" ? "0" : "1") +
                           ".0000") != std::string::npos,
             r.output);
  // The counts behind the rates: one collision, found or not; 3 000 ticks are 0.05 minutes.
  BOOST_TEST(r.output.find(std::string("\ncollisions=1 found=") + (net == "nan" ? "0" : "1") +
                           " false_alarms=") != std::string::npos,
             r.output);
  BOOST_TEST(r.output.find(" minutes=0.050\n") != std::string::npos, r.output);
  const auto bad = run("cacc-replay --log " + d / "s.h5" + " --columns 0 1");
  BOOST_TEST(bad.status != 0);
  BOOST_TEST(bad.output.find("compiled for 7") != std::string::npos, bad.output);
}

BOOST_AUTO_TEST_SUITE_END()
