// cacc-train and cacc-evaluate: a model trained, saved, logged, evaluated and resumed
// exactly; bad requests leave nothing.
#include "cacc/core/network.hpp"
#include "cacc/data.hpp"
#include "cacc/io/model_file.hpp"
#include "cacc/models/thesis.hpp"
#include "cli_common.hpp"
#include "tb_reader.hpp"

#include <nlohmann/json.hpp>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

using namespace cacc;
using namespace cacc::test;
namespace fs = std::filesystem;

BOOST_AUTO_TEST_SUITE(train_and_evaluate)

BOOST_AUTO_TEST_CASE(trains_saves_and_evaluates) {
  TempDir d;
  for (int s : {1, 2}) simulate(d, s);
  // 180 windows (under the sanitizers 72: a sanitized ThesisNet epoch is slow, and the 10
  // epochs below check what training writes, not how well it learns).
  BOOST_TEST_REQUIRE(run("cacc-dataset --logs " + d / "s1.h5" + " " + d / "s2.h5" +
                         " --joints 2 --stride 20 --max-per-class " + (sanitized ? "24" : "60") +
                         " --test-fraction 0.3 --out " + d / "ds.h5")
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
  // The dataset has no Predict split: an empty CSV and exit 0 before, one line now.
  const auto none = run("cacc-train --dataset " + d / "ds.h5" + " --model " + d / "m.h5" +
                        " --predict-split Predict --predictions " + d / "pred");
  BOOST_TEST(none.status != 0);
  BOOST_TEST(none.output.find("ds.h5: split Predict has no samples") != std::string::npos,
             none.output);
  BOOST_TEST(!fs::exists(d / "pred"));
  // --init: training starts from a model's weights. With a learning rate of 1e-9 one epoch
  // leaves its first kernel where it was; from the random start it is not.
  auto kernel = [](const std::string& p) {
    return io::load_model(p, models::ThesisNet::topology()).weights.layers[0].arrays[0];
  };
  for (const bool init : {true, false}) {
    const auto ft = run("cacc-train --dataset " + d / "ds.h5" + " --model " + d / "ft.h5" +
                        " --epochs 1 --patience 0 --learning-rate 1e-9 --seed 5" +
                        (init ? " --init " + d / "m.h5" : std::string()));
    BOOST_TEST_REQUIRE(ft.status == 0, ft.output);
    const auto from = kernel(d / "m.h5"), to = kernel(d / "ft.h5");
    BOOST_TEST_REQUIRE(from.size() == to.size());
    double worst = 0;
    for (std::size_t i = 0; i < from.size(); ++i)
      worst = std::max(worst, double(std::abs(from[i] - to[i])));
    if (init)
      BOOST_TEST(worst < 1e-5, worst);
    else
      BOOST_TEST(worst > 1e-3, worst);
  }
  // A run estimated above --max-memory-mb is refused before its first epoch (cacc-tune gives
  // every trial its share of the node this way), naming the estimate and the limit; the
  // estimate of a run that starts is in its result.
  const auto big = run("cacc-train --dataset " + d / "ds.h5" + " --model " + d / "big.h5" +
                       " --epochs 1 --max-memory-mb 50 --batch-size 64");
  BOOST_TEST(big.status == 1, big.output);
  BOOST_TEST(lines(big.output) == 1u, big.output);
  // (the batch it names is the one it would run: 64, or the training samples when fewer)
  BOOST_TEST(big.output.find("samples with --batch-size ") != std::string::npos, big.output);
  BOOST_TEST(big.output.find(" needs about ") != std::string::npos, big.output);
  BOOST_TEST(big.output.find("more than --max-memory-mb's 50 MB") != std::string::npos, big.output);
  BOOST_TEST(!fs::exists(d / "big.h5"));
  // A full disk (a 64 kB file-size limit) when the history (written first) and the 2.2 MB model
  // are written: one line naming the file, no model, no history and no temporary left (in the
  // Release build: a sanitized epoch is slow, and the mechanism is the one cli.simulate_and_dataset
  // checks there too).
  if (!sanitized) {
    const auto full = run("sh -c \"trap '' XFSZ; ulimit -f 64; exec " + std::string(CACC_BIN_DIR) +
                          "/cacc-train --dataset " + d / "ds.h5" + " --model " + d / "full.h5" +
                          " --epochs 1 --patience 0\"");
    BOOST_TEST(full.status == 1, full.output);
    const std::string said = full.output.substr(full.output.rfind("error: "));
    BOOST_TEST(lines(said) == 1u, full.output);
    BOOST_TEST(said.find(d / "full.") != std::string::npos, full.output);
    BOOST_TEST(said.find("(File too large)") != std::string::npos, full.output);
    BOOST_TEST(!fs::exists(d / "full.h5"));
    BOOST_TEST(!fs::exists(d / "full.history.csv"));
    BOOST_TEST(!fs::exists(d / "full.history.png"));
    for (const auto& e : fs::directory_iterator(d.path))
      BOOST_TEST(e.path().string().find(".tmp-") == std::string::npos, e.path());
  }
  // Windows cut with another lead than the model's were evaluated as if they fitted.
  const auto ds90 = run("cacc-dataset --logs " + d / "s1.h5" + " " + d / "s2.h5" +
                        " --joints 2 --stride 20 --max-per-class 10 --test-fraction 0.5 " +
                        "--lead 90 --out " + d / "ds90.h5");
  BOOST_TEST_REQUIRE(ds90.status == 0, ds90.output);
  const auto lead = run("cacc-evaluate --model " + d / "m.h5" + " --dataset " + d / "ds90.h5" +
                        " --out " + d / "ev90");
  BOOST_TEST(lead.status != 0);
  BOOST_TEST(lead.output.find("its windows lead their decision point by 90 ms, the model's by 50 "
                              "ms") != std::string::npos,
             lead.output);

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
  // Leave-pair-out: one fold per (joint, class) pair of the Train split, each scored by a model
  // that never saw that class on that joint; pooled = the windows' accuracy over all folds.
  const auto lpo = run("cacc-train --dataset " + d / "ds.h5" +
                       " --cv-only --cv leave-pair-out --epochs 1 --patience 0 --seed 5 --result " +
                       d / "lpo.json");
  BOOST_TEST_REQUIRE(lpo.status == 0, lpo.output);
  {
    std::ifstream is(d / "lpo.json");
    const auto j = nlohmann::json::parse(is).at("leave_pair_out");
    const auto tensors = data::read_tensor_dataset(d / "ds.h5");
    std::map<std::pair<int, std::string>, std::size_t> want;
    for (std::size_t i = 0; i < tensors.size(); ++i)
      if (tensors.split[i] == 0) ++want[{tensors.joint[i], tensors.class_names[tensors.y[i]]}];
    std::map<std::pair<int, std::string>, std::size_t> got;
    double right = 0, total = 0;
    for (const auto& p : j.at("pairs")) {
      got[{p.at("joint").get<int>(), p.at("class").get<std::string>()}] = p.at("windows");
      right += p.at("accuracy").get<double>() * p.at("windows").get<double>();
      total += p.at("windows").get<double>();
    }
    BOOST_TEST(want.size() >= 2u);
    BOOST_TEST((got == want));
    BOOST_TEST(std::abs(j.at("pooled").get<double>() - right / total) < 1e-9);
    BOOST_TEST(lpo.output.find("leave-pair-out (" + std::to_string(want.size()) + " pairs)") !=
                   std::string::npos,
               lpo.output);
  }
  // More folds than the data has groups: refused, not scored as empty folds of accuracy 0.
  const auto many = run("cacc-train --dataset " + d / "ds.h5" + " --cv-only --kfold 100");
  BOOST_TEST(many.status != 0);
  BOOST_TEST(many.output.find("--kfold 100: the data has only") != std::string::npos, many.output);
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
      // Values that used to pass silently (a learning rate of -1, 0 or NaN became 0.001) or
      // crash (--clahe-tiles 0: SIGFPE in OpenCV), refused before any work.
      {"cacc-train --dataset x --model " + d / "m.h5" + " --learning-rate -1",
       "--learning-rate: -1 is not > 0"},
      {"cacc-train --dataset x --model " + d / "m.h5" + " --learning-rate 0",
       "--learning-rate: 0 is not > 0"},
      {"cacc-train --dataset x --model " + d / "m.h5" + " --learning-rate nan",
       "'nan' is not a finite number"},
      {"cacc-train --dataset x --model " + d / "m.h5" + " --clahe-tiles 0",
       "--clahe-tiles: 0 is not >= 1"},
      {"cacc-train --dataset x --model " + d / "m.h5" + " --clahe-tiles 64",
       "CLAHE tiles 64 is not in 1..32"},
      {"cacc-train --dataset x --model " + d / "m.h5" + " --kfold 1", "--kfold 1"},
      // --init of a model of another network, refused before the data is read
      {"cacc-train --dataset x --model " + d / "m.h5" + " --init " +
           test::fixture("odd_net.model.h5"),
       "odd_net.model.h5: model topology does not match"},
      {"cacc-train --dataset x --model " + d / "m.h5" + " --patience -2",
       "--patience: -2 is not >= 0"},
      {"cacc-train --dataset x --model " + d / "m.h5" + " --seed -1", "--seed: -1 is not >= 0"},
      {"cacc-train --dataset x --model " + d / "m.h5" + " --momentum 2",
       "--momentum: 2 is not >= 0 and <= 0.9999"},
      // Outputs checked before the data is read or an epoch runs (the model was written and
      // then --result failed; an unwritable --model was found after training).
      {"cacc-train --dataset x --model " + d / "no/dir/m.h5", "no/dir/m.h5: cannot write there"},
      {"cacc-train --dataset x --model " + d / "m.h5" + " --result " + d / "no/dir/r.json",
       "no/dir/r.json: cannot write there"},
      // What cacc-tune checks a space with before it compiles anything.
      {"cacc-train --dataset x --check-flags --learning-rate -1", "--learning-rate: -1 is not > 0"},
      // A C++ keyword as the namespace gave a header that does not compile.
      {"cacc-export --model " + std::string(CACC_SOURCE_DIR) + "/models/default-image.h5 --out " +
           d / "h.hpp" + " --namespace int",
       "--namespace 'int': 'int' is a C++ keyword"},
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
  BOOST_TEST(!fs::exists(d / "h.hpp"));
  const auto ok = run("cacc-train --dataset x --check-flags --learning-rate 0.01");
  BOOST_TEST(ok.status == 0, ok.output);
  BOOST_TEST(ok.output.find("flags ok") != std::string::npos, ok.output);
}

BOOST_AUTO_TEST_SUITE_END()
