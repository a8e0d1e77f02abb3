// cacc-predict: probabilities against PyTorch, images and log windows alike, bad input
// failing in one line; the shipped model and the main job.
#include "cacc/io/hdf5.hpp"
#include "cacc/models/thesis.hpp"
#include "cacc/version.hpp"
#include "cli_common.hpp"
#include "common.hpp"
#include "thesis_data.hpp"

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <sstream>
#include <thread>

using namespace cacc;
using namespace cacc::test;
namespace fs = std::filesystem;

namespace {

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
      {predict(d.str(), x, csv), "is a directory, not a file"},
      {predict(d / "junk.h5", x, csv), "not a readable HDF5 file"},
      {predict(x, x, csv), "not a cacc model file"},
      {predict(test::fixture("odd_net.model.h5"), x, csv), "matches no network compiled"},
      {predict(thesis, test::fixture("odd_net.io.h5"), csv), "holds samples of 28x20x1"},
      {predict(thesis, d / "missing.h5", csv), "no such file"},
      {predict(thesis, x, csv) + " --raw-dataset /nope", "missing dataset /nope"},
      {predict(thesis, x, d / "no/such/dir/out.csv"), "cannot"},
      {predict(thesis, d / "empty.h5", csv), "empty.h5: /x holds no samples"},
  };
  { // a batch of no samples (exited 0 with an empty CSV)
    h5::File f = h5::File::create(d / "empty.h5");
    const float none = 0;
    h5::write_array<float>(f.id(), "x", {0, 32, 32, 3}, &none, "");
    f.close();
  }
  for (const auto& c : cases) {
    const auto r = run(c.args);
    BOOST_TEST(r.status != 0, c.args);
    BOOST_TEST(lines(r.output) == 1u, c.args << " printed:\n" << r.output);
    BOOST_TEST(r.output.find(c.message) != std::string::npos, c.args << " printed: " << r.output);
    BOOST_TEST(!fs::exists(csv), c.args);
  }
  BOOST_TEST(std::distance(fs::directory_iterator(d.path), fs::directory_iterator{}) == 2);
}

/// name -> probabilities, from a cacc-predict CSV.
std::map<std::string, std::vector<float>> read_predictions(const std::string& csv) {
  std::ifstream in(csv);
  std::string line;
  std::getline(in, line);
  // A log's windows also say where they are (cli.json_outputs checks those columns).
  BOOST_TEST((line == "path;class_id;label;p0;p1;p2" ||
              line == "path;class_id;label;p0;p1;p2;time_ms;joint;true_class_id"),
             line);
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
  // One image as --input: the same prediction as in its folder.
  const std::string one = a.begin()->first;
  r = run("cacc-predict --model " + model + " --input " + d / ("img/" + one) + " --output " +
          d / "p_one");
  BOOST_TEST_REQUIRE(r.status == 0, r.output);
  const auto single = read_predictions(d / "p_one/predictions.csv");
  BOOST_TEST_REQUIRE(single.size() == 1u);
  for (int k = 0; k < 3; ++k)
    BOOST_TEST(std::abs(single.begin()->second[k] - a.at(one)[k]) <= 1e-6f);
  // Again into the folder of the 12-image run: its images/ holds this run's one image only.
  r = run("cacc-predict --model " + model + " --input " + d / ("img/" + one) + " --output " +
          d / "p_img");
  BOOST_TEST_REQUIRE(r.status == 0, r.output);
  BOOST_TEST(std::distance(fs::directory_iterator(d / "p_img/images"), fs::directory_iterator{}) ==
             1);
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
  // A PNG with one byte of its image data flipped: libpng used to print its own line first.
  fs::create_directories(d / "flipped");
  {
    std::ifstream in(d / "bad/window_tau_ext_14_spec_1100.png", std::ios::binary);
    std::string bytes((std::istreambuf_iterator<char>(in)), {});
    bytes[200] = char(bytes[200] ^ 0xff);
    std::ofstream(d / "flipped/window_tau_ext_14_spec_1100.png", std::ios::binary) << bytes;
  }
  struct Case {
    std::string args, message;
  } cases[] = {
      {"--input " + d / "empty", "no PNG images"},
      {"--input " + d / "bad", "window_tau_ext_14_spec_1200.png: not a readable image"},
      {"--input " + d / "flipped", "window_tau_ext_14_spec_1100.png: not a readable image"},
      {"--input " + d / "nothing", "no such file"},
      {"--input " + log + " --joint 9 --start 1100 --end 1101", "no joint 9"},
      {"--input " + log + " --joint 14 --start 900 --end 1101", "outside"},
      {"--input " + log + " --joint 14 --end 1101", "--start is missing"},
      {"--input " + log + " --loop --joint 14", "--loop runs the whole log; --joint, --start"},
      {"--model " + test::fixture("odd_net.model.h5") + " --input " + d / "bad",
       "matches no network"},
      {"--model " + std::string(CACC_SOURCE_DIR) + "/models/default.h5 --input " + d / "bad",
       "a whole-arm model ('profile_arm_detrend'); an image shows one joint's window"},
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

BOOST_AUTO_TEST_CASE(every_program_prints_its_version_and_help) {
  // (cacc-tune is not built under the sanitizers: its end-to-end tests are the Release build's)
  std::vector<std::string> programs{
      "cacc-predict",  "cacc-spectrogram", "cacc-simulate", "cacc-dataset", "cacc-train",
      "cacc-evaluate", "cacc-threshold",   "cacc-baseline", "cacc-replay",  "cacc-calibrate",
      "cacc-export",   "cacc-convert",     "cacc-mine",     "cacc-ensemble"};
  if (!sanitized) programs.push_back("cacc-tune");
  for (const std::string& p : programs) {
    const auto v = run(p + " --version");
    BOOST_TEST(v.status == 0, p);
    BOOST_TEST(v.output == "cacc " + std::string(cacc::version) + "\n", p << ": " << v.output);
    const auto h = run(p + " --help");
    BOOST_TEST(h.status == 0, p);
    BOOST_TEST(h.output.find("--version") != std::string::npos, p);
    // --help ends with an example of the program itself
    const auto at = h.output.rfind("\nExample");
    BOOST_TEST_REQUIRE(at != std::string::npos, p << ": " << h.output);
    BOOST_TEST(h.output.find("\n  " + p + " --", at) != std::string::npos, p << ": " << h.output);
  }
  if (!sanitized) { // cacc-bench (Release only): Google Benchmark's flags, and --version
    const auto v = run("cacc-bench --version");
    BOOST_TEST(v.status == 0);
    BOOST_TEST(v.output == "cacc " + std::string(cacc::version) + "\n", v.output);
  }
  // --threads defaults to the machine's cores
  const std::string cores =
      "=" + std::to_string(std::clamp(std::thread::hardware_concurrency(), 1u, 64u));
  for (const char* p : {"cacc-train", "cacc-dataset"}) {
    const auto h = run(std::string(p) + " --help");
    const auto at = h.output.find("--threads");
    BOOST_TEST_REQUIRE(at != std::string::npos, h.output);
    const auto line = h.output.substr(at, h.output.find('\n', at) - at);
    BOOST_TEST(line.find(cores) != std::string::npos, p << ": " << line);
  }
}

BOOST_AUTO_TEST_CASE(unknown_flag_and_help) {
  BOOST_TEST(run("cacc-predict --no-such-flag").status != 0);
  const auto h = run("cacc-predict --help");
  BOOST_TEST(h.status == 0);
  BOOST_TEST(h.output.find("--model") != std::string::npos);
}

BOOST_AUTO_TEST_SUITE_END()

BOOST_AUTO_TEST_SUITE(shipped_model)

namespace {
/// The line "collisions=C found=F false_alarms=A minutes=M" of cacc-replay or cacc-predict.
struct Counts {
  double collisions = 0, found = 0, alarms = 0, minutes = 0;
};
Counts counts_of(const std::string& out) {
  Counts c;
  const auto at = out.find("\ncollisions=");
  BOOST_TEST_REQUIRE(at != std::string::npos, out);
  BOOST_TEST_REQUIRE(std::sscanf(out.c_str() + at + 1,
                                 "collisions=%lf found=%lf false_alarms=%lf minutes=%lf",
                                 &c.collisions, &c.found, &c.alarms, &c.minutes) == 4,
                     out);
  return c;
}
} // namespace

BOOST_AUTO_TEST_CASE(detects_collisions_in_logs_it_never_saw_at_its_own_operating_point) {
  // docs/default-model.md: trained on simulated seeds 5001-5192 and calibrated on 8001-8012; these
  // seeds are new to it. Plain cacc-replay, no flag: the operating point is the model's. The
  // Release build's check: under the sanitizers the default model's loop runs in
  // predict_without_arguments_runs_the_main_job and cli.cacc_replay (this test took 47 s there).
  if (sanitized) return;
  TempDir d;
  const std::string model = std::string(CACC_SOURCE_DIR) + "/models/default.h5";
  Counts all;
  for (int s : {3001, 3002}) {
    const std::string log = d / ("s" + std::to_string(s) + ".h5");
    auto r = run("cacc-simulate --seed " + std::to_string(s) + " --duration 300 --out " + log);
    BOOST_TEST_REQUIRE(r.status == 0, r.output);
    r = run("cacc-replay --log " + log + " --model " + model);
    BOOST_TEST_REQUIRE(r.status == 0, r.output);
    BOOST_TEST(r.output.find(" source=model\n") != std::string::npos, r.output);
    BOOST_TEST(r.output.find("schedule=whole-arm") != std::string::npos, r.output);
    const Counts c = counts_of(r.output);
    all.collisions += c.collisions, all.found += c.found, all.alarms += c.alarms,
        all.minutes += c.minutes;
  }
  BOOST_TEST_REQUIRE(all.collisions > 0);
  const double recall = all.found / all.collisions, rate = all.alarms / all.minutes;
  BOOST_TEST_MESSAGE("default model, seeds 3001-3002: recall "
                     << recall << " (" << all.found << " of " << all.collisions << "), " << rate
                     << " false alarms a minute");
  BOOST_TEST(recall >= CACC_DEFAULT_MODEL_MIN_RECALL, "recall " << recall);
  BOOST_TEST(rate <= CACC_DEFAULT_MODEL_MAX_FALSE_ALARMS_PER_MIN, "false alarms " << rate);
}

// The main job: the default model in the loop over the built-in log (under the sanitizers one
// task of it). Its lines, files and counts agree with each other, and on another log the same
// loop gives what cacc-replay gives.
BOOST_AUTO_TEST_CASE(predict_without_arguments_runs_the_main_job) {
  TempDir d;
  const auto r = run("sh -c 'cd " + d.path.string() + " && " + CACC_BIN_DIR + "/cacc-predict" +
                     (sanitized ? " --sample-duration 30" : "") + "'");
  BOOST_TEST_REQUIRE(r.status == 0, r.output);
  for (const char* want :
       {"no --input: the built-in sample log (simulated, seed 1, ",
        "\nmodel: ", " (ProfileArmDetrendNet)\n",
        "\nnetwork=ProfileArmDetrendNet representation=profile_arm_detrend "
        "schedule=whole-arm ticks=",
        "\noperating_point=collision_probability=", " source=model\n",
        "\npredictions: ", "\naccuracy: ", "\ncollision_recall=", "\ndetection_delay_ms median=",
        "\nfalse_alarms_per_min=", "\ntick_latency_us p50=", "\nheap_allocations_in_loop=0\n",
        "\nwrote predictions/timeline.png, predictions/events.csv, predictions/summary.txt\n"})
    BOOST_TEST(r.output.find(want) != std::string::npos, want << " not in\n" << r.output);
  const Counts c = counts_of(r.output);
  BOOST_TEST(c.collisions >= 1);
  // events.csv: a row per collision, found as often as the counts say, and the alarms.
  std::ifstream ev(d.path / "predictions/events.csv");
  std::string line;
  std::getline(ev, line);
  BOOST_TEST(line == "event;time_ms;duration_ms;found;delay_ms");
  double rows = 0, found = 0, alarms = 0;
  while (std::getline(ev, line)) {
    if (line.rfind("collision;", 0) == 0) ++rows, found += line.find(";1;") != std::string::npos;
    alarms += line.rfind("false_alarm;", 0) == 0;
  }
  BOOST_TEST(rows == c.collisions);
  BOOST_TEST(found == c.found);
  BOOST_TEST(alarms == c.alarms);
  const cv::Mat timeline = cv::imread(d.path / "predictions/timeline.png");
  BOOST_TEST(timeline.cols == 1600);
  BOOST_TEST(timeline.rows > 700); // 7 joint panels and two state strips
  std::ifstream sum(d.path / "predictions/summary.txt");
  const std::string summary((std::istreambuf_iterator<char>(sum)), {});
  BOOST_TEST(summary.find("\ncollision_recall=") != std::string::npos, summary);

  // The same loop on a log file, against cacc-replay: the Release build's check (under the
  // sanitizers a log file goes through cacc-predict in shipped_image_model; this half took half
  // of the test's 150 s there).
  if (sanitized) return;
  simulate(d, 3003);
  const auto p = run("cacc-predict --input " + d / "s3003.h5" + " --output " + d / "p");
  const auto q = run("cacc-replay --log " + d / "s3003.h5");
  BOOST_TEST_REQUIRE(p.status == 0, p.output);
  BOOST_TEST_REQUIRE(q.status == 0, q.output);
  for (const char* key : {"\ncollisions=", "\ncollision_recall=", "\ndetection_delay_ms ",
                          "\nfalse_alarms_per_min="}) {
    const auto a = p.output.find(key), b = q.output.find(key);
    BOOST_TEST_REQUIRE(a != std::string::npos, key << " not in\n" << p.output);
    BOOST_TEST_REQUIRE(b != std::string::npos, key << " not in\n" << q.output);
    BOOST_TEST(p.output.substr(a, p.output.find('\n', a + 1) - a) ==
                   q.output.substr(b, q.output.find('\n', b + 1) - b),
               key);
  }
}

BOOST_AUTO_TEST_SUITE_END()

// models/default-image.h5: trained only on simulated logs (docs/default-model.md), the default
// for images and thesis-format directories.
BOOST_AUTO_TEST_SUITE(shipped_image_model)

BOOST_AUTO_TEST_CASE(is_the_default_for_images_and_thesis_directories) {
  TempDir d;
  simulate(d, 4);
  auto r =
      run("cacc-dataset --logs " + d / "s4.h5" +
          " --label-by-joint --stride 3 --max-per-class 12 --test-fraction 0 --out " + d / "img");
  BOOST_TEST_REQUIRE(r.status == 0, r.output);
  r = run("cacc-evaluate --dataset " + d / "img" + " --split Train --out " + d / "eval");
  BOOST_TEST_REQUIRE(r.status == 0, r.output);
  std::ifstream report(d / "eval/report.txt");
  const std::string text{std::istreambuf_iterator<char>(report), {}};
  BOOST_TEST(text.find("models/default-image.h5") != std::string::npos, text);
  std::string png;
  for (const auto& e : fs::recursive_directory_iterator(d / "img"))
    if (e.path().extension() == ".png") png = e.path().string();
  BOOST_TEST_REQUIRE(!png.empty());
  r = run("cacc-predict --input " + png + " --output " + d / "pred");
  BOOST_TEST_REQUIRE(r.status == 0, r.output);
  BOOST_TEST(r.output.find("models/default-image.h5") != std::string::npos, r.output);
  // A log still gets the log model (in the loop: it is a whole-arm model), and a tensor dataset
  // needs --model.
  r = run("cacc-predict --input " + d / "s4.h5" + " --output " + d / "pred-log");
  BOOST_TEST_REQUIRE(r.status == 0, r.output);
  BOOST_TEST(r.output.find("models/default.h5") != std::string::npos, r.output);
  r = run("cacc-dataset --logs " + d / "s4.h5" +
          " --representation profile --stride 3 --max-per-class 5 --test-fraction 0 --out " +
          d / "p.h5");
  BOOST_TEST_REQUIRE(r.status == 0, r.output);
  r = run("cacc-evaluate --dataset " + d / "p.h5" + " --split Train --out " + d / "eval2");
  BOOST_TEST(r.status == 1, r.output);
  BOOST_TEST(r.output.find("--model is needed for a tensor dataset") != std::string::npos,
             r.output);
  BOOST_TEST(lines(r.output) == 1u, r.output);
}

BOOST_AUTO_TEST_CASE(classifies_the_real_train_images, *test::needs_thesis_data()) {
  // The target: at least 0.80 on the thesis's real Train images, which it never saw
  // (docs/default-model.md: 0.829 for this model, 0.840 +- 0.010 over 3 training seeds).
  if (sanitized) return; // 3 402 images: the Release build's check
  const auto r = run("cacc-evaluate --dataset " + std::string(CACC_THESIS_DATA) +
                     " --split Train --out " + TempDir{} / "eval");
  BOOST_TEST_REQUIRE(r.status == 0, r.output);
  const auto at = r.output.rfind("accuracy: ");
  BOOST_TEST_REQUIRE(at != std::string::npos);
  BOOST_TEST(std::stod(r.output.substr(at + 10)) >= 0.80, r.output.substr(at));
}

BOOST_AUTO_TEST_SUITE_END()
