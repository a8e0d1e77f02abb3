// The profile networks end to end: dataset, train, evaluate, predict, replay and export.
#include "cacc/models/profile.hpp"
#include "cacc/core/network.hpp"
#include "cacc/data.hpp"
#include "cacc/image.hpp"
#include "cacc/io/model_file.hpp"
#include "cli_common.hpp"

#include <filesystem>
#include <fstream>
#include <iterator>
#include <nlohmann/json.hpp>

using namespace cacc;
using namespace cacc::test;
namespace fs = std::filesystem;

namespace {
/// d/s<seed>.h5, a simulated log of `seconds` (the ensemble and recipe cases need no more: their
/// checks are of what is trained and written, not of how well).
void simulate_for(const TempDir& d, int seed, int seconds) {
  const auto r =
      run("cacc-simulate --seed " + std::to_string(seed) + " --duration " +
          std::to_string(seconds) + " --out " + d / ("s" + std::to_string(seed) + ".h5"));
  BOOST_TEST_REQUIRE(r.status == 0, r.output);
}
} // namespace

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
  const auto from_images = data::load_profiles(both, {false, true});
  BOOST_TEST_REQUIRE(from_images.size() == h5.x.size());
  BOOST_TEST(from_images == h5.x);

  r = run("cacc-train --dataset " + d / "img" + " --net profile --model " + d / "pm.h5" +
          " --epochs 3 --patience 0 --augment --seed 2");
  BOOST_TEST_REQUIRE(r.status == 0, r.output);
  BOOST_TEST(r.output.find("spectrum profiles of") != std::string::npos, r.output);
  // The decoded profiles were cached (data/input_cache.hpp): classifying Train again reads them,
  // and gives what decoding the images again (--no-cache) gives. (Release build: test_data checks
  // the cache itself under the sanitizers.)
  setenv("CACC_CACHE_DIR", (d / "cache").c_str(), 1);
  std::string predicted[2];
  for (int k = 0; k < 3 && !sanitized; ++k) {
    const auto p =
        run("cacc-train --dataset " + d / "img" + " --net profile --model " + d / "pm.h5" +
            " --predict-split Train --predictions " + d / "tp" + (k == 2 ? " --no-cache" : ""));
    BOOST_TEST_REQUIRE(p.status == 0, p.output);
    const char* says[] = {"cached the inputs of", "read the inputs of", "loading the spectrum"};
    BOOST_TEST(p.output.find(says[k]) != std::string::npos, p.output);
    if (k == 2) BOOST_TEST(p.output.find("inputs of") == std::string::npos, p.output);
    if (k > 0) predicted[k - 1] = read_text(d / "tp/predictions.csv");
  }
  BOOST_TEST(predicted[0] == predicted[1]);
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
  for (const char* k : {"cacc::models::ProfileArmDetrendNet",
                        "cacc::dsp::repr::ProfileArm<7, true>", "// Build with -std=c++20",
                        "\n// link with: -lfftw3\n", "target_link_libraries(app PRIVATE"})
    BOOST_TEST(header.find(k) != std::string::npos, k);
}

// --ensemble K: K networks in one model file (member 0 is what the same flags train without
// it), its probabilities the mean of theirs in every app: predictions against the members run
// one by one here, the real-time loop, the exported header; every fold trains K too.
BOOST_AUTO_TEST_CASE(an_ensemble_trains_as_one_model_and_predicts_its_members_mean) {
  TempDir d;
  for (int s : {1, 2}) simulate_for(d, s, 120);
  const std::string logs = " --logs " + d / "s1.h5" + " " + d / "s2.h5";
  auto r = run("cacc-dataset" + logs +
               " --joints 2 4 --stride 20 --max-per-class 40 --test-fraction 0.3 --seed 4"
               " --representation profile --out " +
               d / "p.h5");
  BOOST_TEST_REQUIRE(r.status == 0, r.output);
  const std::string base = "cacc-train --dataset " + d / "p.h5" +
                           " --net profile --epochs 2 --patience 0 --seed 6 --threads 1";
  r = run(base + " --model " + d / "one.h5");
  BOOST_TEST_REQUIRE(r.status == 0, r.output);
  r = run(base + " --model " + d / "ens.h5" + " --ensemble 3 --kfold 2 --result " + d / "r.json");
  // (3 members over 2 folds and the model: 9 trainings, about 2 s here)
  BOOST_TEST_REQUIRE(r.status == 0, r.output);
  for (const char* k : {"fold 2/2, member 3/3", "model, member 2/3", "member 3/3: validation",
                        "ensemble of 3; best epochs"})
    BOOST_TEST(r.output.find(k) != std::string::npos, k << " not in\n" << r.output);
  const auto t = models::ProfileNet::topology();
  const auto one = io::load_model(d / "one.h5", t), ens = io::load_model(d / "ens.h5", t);
  BOOST_TEST_REQUIRE(ens.members() == 3);
  const auto members = ens.all();
  for (std::size_t l = 0; l < t.layers.size(); ++l) // member 0: the single network, exactly
    BOOST_TEST(members[0].layers[l].arrays == one.weights.layers[l].arrays);
  BOOST_TEST(members[1].layers[0].arrays != members[0].layers[0].arrays);
  BOOST_TEST(members[2].layers[0].arrays != members[1].layers[0].arrays);
  BOOST_TEST(fs::exists(d / "ens.history.member_3.csv"));
  {
    std::ifstream is(d / "r.json");
    const auto j = nlohmann::json::parse(is);
    BOOST_TEST(j.at("ensemble").get<int>() == 3);
    BOOST_TEST(j.at("member_val_accuracy").size() == 3u);
  }
  // Predictions: the mean of the three members' probabilities, each member run on its own.
  r = run(base + " --model " + d / "ens.h5" + " --predict-split Test --predictions " + d / "pr");
  BOOST_TEST_REQUIRE(r.status == 0, r.output);
  const auto test_split = data::read_tensor_dataset(d / "p.h5").select(1);
  std::vector<std::unique_ptr<Network<models::ProfileNet>>> nets;
  for (const auto& w : members) nets.push_back(make_network<models::ProfileNet>(w));
  std::ifstream csv(d / "pr/predictions.csv");
  std::string line;
  std::getline(csv, line); // index;class_id;label;p0;p1;p2;true_class_id
  std::size_t rows = 0;
  double spread = 0;
  while (std::getline(csv, line)) {
    std::vector<std::string> f;
    for (std::size_t a = 0, b; (b = line.find(';', a)), true; a = b + 1) {
      f.push_back(line.substr(a, b == std::string::npos ? b : b - a));
      if (b == std::string::npos) break;
    }
    const std::size_t i = std::stoul(f[0]);
    std::array<double, 3> mean{};
    std::array<float, 3> p{};
    for (std::size_t m = 0; m < 3; ++m) {
      nets[m]->forward(std::span<const float, 258>(test_split.x.data() + i * 258, 258), p);
      for (std::size_t c = 0; c < 3; ++c) mean[c] += p[c] / 3.0;
      if (m == 0) spread = std::max(spread, std::abs(double(p[0]) - std::stod(f[3])));
    }
    for (std::size_t c = 0; c < 3; ++c)
      BOOST_TEST(std::abs(std::stod(f[3 + c]) - mean[c]) < 1e-5, line);
    ++rows;
  }
  BOOST_TEST(rows == test_split.y.size());
  BOOST_TEST(spread > 1e-4); // the mean is not member 0's
  const auto ev = run("cacc-evaluate --model " + d / "ens.h5" + " --dataset " + d / "p.h5" +
                      " --split Test --out " + d / "e");
  BOOST_TEST(ev.status == 0, ev.output);
  // In the loop and exported for one.
  r = run("cacc-replay --log " + d / "s1.h5" + " --model " + d / "ens.h5" +
          " --start 5000 --end 5400");
  BOOST_TEST_REQUIRE(r.status == 0, r.output);
  BOOST_TEST(r.output.find("heap_allocations_in_loop=0\n") != std::string::npos, r.output);
  r = run("cacc-export --model " + d / "ens.h5" + " --out " + d / "ens.hpp");
  BOOST_TEST_REQUIRE(r.status == 0, r.output);
  const std::string header = read_text(d / "ens.hpp");
  for (const char* k : {"inline constexpr int members = 3;", "inline constexpr float m2_l0_0[",
                        "std::vector<cacc::Weights> ensemble()"})
    BOOST_TEST(header.find(k) != std::string::npos, k);
  // What an ensemble cannot do, said before any training.
  for (const std::string& bad : std::vector<std::string>{
           " --ensemble 0", " --ensemble 65", " --ensemble 2 --checkpoint " + d / "ck.h5"}) {
    r = run(base + " --model " + d / "x.h5" + bad);
    BOOST_TEST(r.status != 0, bad);
    BOOST_TEST(r.output.find("--") != std::string::npos, r.output);
    BOOST_TEST(!fs::exists(d / "x.h5"));
  }
}

// cacc-train on a thesis-format directory with no --net: the default recipe (ProfileNet, an
// ensemble, fine-tuned from the shipped pre-trained model), each part where its flag is absent.
// With a learning rate of 1e-9 each member stays where the shipped model's member started it.
BOOST_AUTO_TEST_CASE(the_default_recipe_fine_tunes_the_shipped_model_on_a_thesis_directory) {
  TempDir d;
  for (int s : {1, 2}) simulate_for(d, s, 120);
  auto r = run("cacc-dataset --logs " + d / "s1.h5" + " " + d / "s2.h5" +
               " --joints 2 4 --stride 20 --max-per-class 20 --test-fraction 0.3 --seed 4 --out " +
               d / "img");
  BOOST_TEST_REQUIRE(r.status == 0, r.output);
  const std::string shipped = std::string(CACC_SOURCE_DIR) + "/models/default-image.h5";
  const std::string base = "cacc-train --dataset " + d / "img" + " --seed 2 --learning-rate 1e-9";
  r = run(base + " --epochs 1 --model " + d / "m.h5");
  BOOST_TEST_REQUIRE(r.status == 0, r.output);
  BOOST_TEST(r.output.find("the default recipe for a thesis-format directory: --net profile "
                           "--epochs 1 --ensemble 5 --augment --init " +
                           shipped) != std::string::npos,
             r.output);
  const auto t = models::ProfileNet::topology();
  const auto pre = io::load_model(shipped, t).all();
  const auto tuned = io::load_model(d / "m.h5", t);
  BOOST_TEST(tuned.info.metadata.at("representation") == "profile");
  BOOST_TEST_REQUIRE(tuned.members() == 5);
  const auto members = tuned.all();
  auto distance = [](const std::vector<float>& a, const std::vector<float>& b) {
    float m = 0;
    for (std::size_t i = 0; i < a.size(); ++i) m = std::max(m, std::abs(a[i] - b[i]));
    return m;
  };
  for (std::size_t m = 0; m < members.size(); ++m) // member m from shipped member m mod its size
    BOOST_TEST(distance(members[m].layers[0].arrays[0], pre[m % pre.size()].layers[0].arrays[0]) <
               1e-5f);
  // Its model classified and exported with no --net: the network is the one the file fits.
  r = run("cacc-train --dataset " + d / "img" + " --model " + d / "m.h5" +
          " --predict-split Test --predictions " + d / "pr");
  BOOST_TEST(r.status == 0, r.output);
  BOOST_TEST(fs::exists(d / "pr/predictions.csv"));
  r = run("cacc-train --model " + d / "m.h5" + " --export-header " + d / "m.hpp");
  BOOST_TEST(r.status == 0, r.output);
  BOOST_TEST(read_text(d / "m.hpp").find("inline constexpr int members = 5;") != std::string::npos);
  // --init none: the recipe from a random start; --ensemble 2: two members; --no-augment.
  r = run(base + " --epochs 1 --init none --ensemble 2 --no-augment --model " + d / "n.h5");
  BOOST_TEST_REQUIRE(r.status == 0, r.output);
  BOOST_TEST(r.output.find("--ensemble 2\n") != std::string::npos, r.output); // no --augment
  const auto fresh = io::load_model(d / "n.h5", t);
  BOOST_TEST(fresh.members() == 2);
  BOOST_TEST(distance(fresh.weights.layers[0].arrays[0], pre[0].layers[0].arrays[0]) > 1e-2f);
  // Another --net is the user's choice: no recipe.
  if (!sanitized) {
    r = run(base + " --epochs 1 --net thesis --model " + d / "t.h5");
    BOOST_TEST_REQUIRE(r.status == 0, r.output);
    BOOST_TEST(r.output.find("default recipe") == std::string::npos, r.output);
    BOOST_TEST(io::read_model_info(d / "t.h5").ensemble == 1);
  }
}

BOOST_AUTO_TEST_SUITE_END()
