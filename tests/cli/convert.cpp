// cacc-convert: a lab's own logs (a CSV at 500 Hz with jitter and a duplicated stamp, a MATLAB
// file) through convert -> dataset -> train -> replay; what it refuses; training at 500 Hz.
#include "cacc/data/tensor_dataset.hpp"
#include "cacc/dsp/representation.hpp"
#include "cacc/eval/detection.hpp"
#include "cacc/io/log_file.hpp"
#include "cacc/io/model_file.hpp"
#include "cli_common.hpp"

#include <matio.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>

using namespace cacc;
using namespace cacc::test;
namespace fs = std::filesystem;

namespace {

bool has(const std::string& s, const std::string& part) {
  return s.find(part) != std::string::npos;
}

/// The simulated log at half its rate as a Franka-like CSV export: time in s with up to
/// +-0.2 ms of jitter, one stamp written twice; its events in an events file.
void write_csv_500hz(const io::TorqueLog& log, const std::string& csv, const std::string& events) {
  std::ofstream f(csv);
  f << "time,tau_ext_hat_filtered_0";
  for (std::size_t j = 1; j < log.joints(); ++j) f << ",tau_ext_hat_filtered_" << j;
  f << ",robot_mode\n";
  char buf[64];
  for (std::size_t i = 0; i < log.samples(); i += 2) {
    const double jitter = 0.0002 * std::sin(double(i) * 0.7);
    for (int rep = 0; rep < (i == 1000 ? 2 : 1); ++rep) {
      std::snprintf(buf, sizeof buf, "%.7f", double(log.time_ms[i]) / 1000.0 + jitter);
      f << buf;
      for (std::size_t j = 0; j < log.joints(); ++j) {
        std::snprintf(buf, sizeof buf, ",%.9g", log.at(i, j));
        f << buf;
      }
      f << ",2\n";
    }
  }
  std::ofstream e(events);
  e << "start_ms;end_ms;class\n";
  for (const auto& ev : log.events)
    e << ev.start_ms << ";" << ev.end_ms << ";" << int(ev.cls) << "\n";
}

/// The log as a MATLAB v5 file: time (ms) N x 1, tau_ext N x J, label N x 1 (matio writes it,
/// as MATLAB's save -v7 does).
void write_mat(const io::TorqueLog& log, const std::string& path) {
  mat_t* mat = Mat_CreateVer(path.c_str(), nullptr, MAT_FT_MAT5);
  BOOST_REQUIRE(mat);
  const std::size_t n = log.samples(), J = log.joints();
  std::vector<double> t(n), tau(n * J), lab(n);
  for (std::size_t i = 0; i < n; ++i) {
    t[i] = double(log.time_ms[i]);
    lab[i] = log.label[i];
    for (std::size_t j = 0; j < J; ++j) tau[i + j * n] = log.at(i, j); // column-major
  }
  std::size_t d1[2] = {n, 1}, dJ[2] = {n, J};
  for (auto [name, dims, data] :
       {std::tuple{"time_ms", d1, t.data()}, std::tuple{"tau_ext", dJ, tau.data()},
        std::tuple{"label", d1, lab.data()}}) {
    matvar_t* v = Mat_VarCreate(name, MAT_C_DOUBLE, MAT_T_DOUBLE, 2, dims, data, 0);
    BOOST_REQUIRE(Mat_VarWrite(mat, v, MAT_COMPRESSION_ZLIB) == 0);
    Mat_VarFree(v);
  }
  Mat_Close(mat);
}

} // namespace

BOOST_AUTO_TEST_SUITE(cacc_convert)

BOOST_AUTO_TEST_CASE(a_500_hz_csv_and_a_mat_file_go_through_dataset_train_and_replay) {
  TempDir d;
  // Two task cycles (one under the sanitizers, where every step is slower).
  BOOST_TEST_REQUIRE(run("cacc-simulate --seed 21 --duration " +
                         std::string(sanitized ? "8" : "30") + " --out " + d / "s.h5")
                         .status == 0);
  const auto orig = io::read_log(d / "s.h5");
  write_csv_500hz(orig, d / "franka.csv", d / "events.csv");
  write_mat(orig, d / "kuka.mat");

  // At its own rate the log converts, and the apps refuse it naming both rates.
  auto r = run("cacc-convert --input " + d / "franka.csv" +
               " --columns tau_ext_hat_filtered_0 "
               "tau_ext_hat_filtered_1 tau_ext_hat_filtered_2 tau_ext_hat_filtered_3 "
               "tau_ext_hat_filtered_4 tau_ext_hat_filtered_5 tau_ext_hat_filtered_6 --events " +
               d / "events.csv" + " --joint-ids 1 2 3 4 5 6 7 --out " + d / "at500.h5");
  BOOST_TEST_REQUIRE(r.status == 0, r.output);
  BOOST_TEST(has(r.output, "timing: 500 Hz, jitter up to 0.200 ms put on the grid, 1 duplicated "
                           "stamps dropped, 0 gaps filled (0 samples), 0 gaps kept"),
             r.output);
  r = run("cacc-replay --log " + d / "at500.h5");
  BOOST_TEST(r.status != 0);
  // (the shipped model is a 1 kHz one: 100 samples)
  BOOST_TEST(has(r.output, "at500.h5: sampled at 500 Hz, but the model's windows are 100 samples "
                           "at 1000 Hz"),
             r.output);
  // ... and says how to resample it, which works: the same log as from the CSV below.
  const std::string told = r.output.substr(r.output.find("cacc-convert --input"));
  BOOST_TEST(has(told, "--resample-hz 1000"), told);
  r = run("cacc-convert --input " + d / "at500.h5" + " --resample-hz 1000 --out " + d / "re.h5");
  BOOST_TEST_REQUIRE(r.status == 0, r.output);

  // Resampled to 1 kHz: the original log again, up to what 500 Hz cannot hold.
  r = run("cacc-convert --input " + d / "franka.csv" +
          " --columns tau_ext_hat_filtered_0 "
          "tau_ext_hat_filtered_1 tau_ext_hat_filtered_2 tau_ext_hat_filtered_3 "
          "tau_ext_hat_filtered_4 tau_ext_hat_filtered_5 tau_ext_hat_filtered_6 --events " +
          d / "events.csv" + " --joint-ids 1 2 3 4 5 6 7 --resample-hz 1000 --out " + d / "c.h5");
  BOOST_TEST_REQUIRE(r.status == 0, r.output);
  BOOST_TEST(has(r.output, "resampled 500 Hz -> 1000 Hz"), r.output);
  const auto c = io::read_log(d / "c.h5");
  BOOST_TEST(c.sample_rate_hz == 1000.0);
  BOOST_TEST_REQUIRE(c.joints() == orig.joints());
  BOOST_TEST(c.time_ms.front() == orig.time_ms.front());
  double err = 0, sig = 0;
  std::size_t diff_labels = 0;
  for (std::size_t i = 200; i + 200 < std::min(c.samples(), orig.samples()); ++i) {
    BOOST_TEST_REQUIRE(c.time_ms[i] == orig.time_ms[i]);
    // (the simulator labels Contact by force, its events by task phase: only the collisions,
    // labelled over their events' intervals, must agree; the simulator's /events round an edge
    // to the millisecond where /label may have the next one)
    diff_labels += (c.label[i] & 2) != (orig.label[i] & 2);
    for (std::size_t j = 0; j < c.joints(); ++j) {
      const double e = c.at(i, j) - orig.at(i, j);
      err += e * e, sig += orig.at(i, j) * orig.at(i, j);
    }
  }
  BOOST_TEST(std::sqrt(err / sig) < 0.02, "relative RMS error " << std::sqrt(err / sig));
  std::size_t collisions = 0;
  for (const auto& e : orig.events) collisions += e.cls == 2;
  BOOST_TEST_REQUIRE(collisions > 0u);
  BOOST_TEST(diff_labels <= 2 * collisions);
  BOOST_TEST(c.events.size() == orig.events.size());
  const auto re = io::read_log(d / "re.h5");
  BOOST_TEST(re.tau == c.tau, boost::test_tools::per_element());
  // (labels: at500.h5's, of the nearest 500 Hz sample, against those of the events at 1 kHz)
  BOOST_TEST_REQUIRE(re.label.size() == c.label.size());
  std::size_t moved = 0;
  for (std::size_t i = 0; i < c.label.size(); ++i) moved += re.label[i] != c.label[i];
  BOOST_TEST(moved <= 2 * c.events.size(), moved << " labels moved");
  BOOST_TEST(re.joint_ids == c.joint_ids, boost::test_tools::per_element());
  BOOST_TEST(re.events.size() == c.events.size());

  // The MATLAB file: one matrix named for all its columns, labels from a variable.
  r = run("cacc-convert --input " + d / "kuka.mat" +
          " --columns tau_ext --label-column label "
          "--joint-ids 1 2 3 4 5 6 7 --out " +
          d / "m.h5");
  BOOST_TEST_REQUIRE(r.status == 0, r.output);
  BOOST_TEST(has(r.output, "time time_ms (ms); 7 torque columns (tau_ext[0] .. tau_ext[6])"),
             r.output);
  const auto m = io::read_log(d / "m.h5");
  BOOST_TEST(m.tau == orig.tau, boost::test_tools::per_element());
  BOOST_TEST(m.label == orig.label, boost::test_tools::per_element());

  // dataset -> train -> replay on both.
  r = run("cacc-dataset --logs " + d / "c.h5" + " " + d / "m.h5" +
          " --representation "
          "profile_arm_detrend --lead 90 --stride 5 --max-per-class " +
          (sanitized ? "60" : "300") + " --split-by log --test-fraction 0 --out " + d / "ds.h5");
  BOOST_TEST_REQUIRE(r.status == 0, r.output);
  r = run("cacc-train --dataset " + d / "ds.h5" +
          " --net profile_arm_detrend --epochs 2 "
          "--patience 0 --seed 1 --model " +
          d / "model.h5");
  BOOST_TEST_REQUIRE(r.status == 0, r.output);
  for (const char* log : {"c.h5", "m.h5"}) {
    if (sanitized && log[0] == 'm') break; // the same samples as c.h5's source
    r = run("cacc-replay --log " + d / log + " --model " + d / "model.h5");
    BOOST_TEST(r.status == 0, r.output);
    BOOST_TEST(has(r.output, "\ncollisions=" + std::to_string(collisions) + " found="), r.output);
  }
}

BOOST_AUTO_TEST_CASE(refuses_bad_requests_before_the_work) {
  TempDir d;
  d.write("a.csv", "t,a\n0,1\n1,2\n2,3\n");
  const auto refused = [&](const std::string& args, const std::string& says) {
    const auto r = run("cacc-convert " + args);
    BOOST_TEST(r.status != 0, args);
    BOOST_TEST(has(r.output, says), r.output);
    BOOST_TEST(lines(r.output) == 1u, r.output);
  };
  refused("--input " + d / "none.csv" + " --out " + d / "x.h5", "none.csv: no such file");
  refused("--input " + d / "a.csv" + " --out " + d / "no/dir/x.h5", "no/dir/x.h5: cannot write");
  refused("--input " + d / "a.csv" + " --out " + d / "x.h5" + " --columns b",
          "no column 'b' for --columns (columns: t, a)");
  refused("--input " + d / "a.csv" + " --out " + d / "x.h5" + " --resample-hz 2000",
          "--resample-hz");
  refused("--input " + d / "a.csv" + " --out " + d / "x.h5" + " --bogus", "--bogus");
  d.write("a.dat", "t,a\n0,1\n");
  refused("--input " + d / "a.dat" + " --out " + d / "x.h5", "say which with --format csv|mat|h5");
  refused("--input " + d / "a.csv" + " --format mat --out " + d / "x.h5", "not a MATLAB .mat file");
  BOOST_TEST(!fs::exists(d / "x.h5"));
  // A header-less, space-separated file: columns by number from 1.
  d.write("bare.txt", "0 1.5 -2 0\n10 2.5 -3 1\n20 3.5 -4 1\n30 4.5 -5 0\n");
  refused("--input " + d / "bare.txt" + " --out " + d / "b.h5",
          "the first row is numbers; a header row of column names is needed (or --no-header");
  const auto r = run("cacc-convert --no-header --input " + d / "bare.txt" + " --out " + d / "b.h5" +
                     " --time-column 1 --columns 2 3 --label-column 4");
  BOOST_TEST_REQUIRE(r.status == 0, r.output);
  const auto log = cacc::io::read_log(d / "b.h5");
  BOOST_TEST(log.sample_rate_hz == 100.0);
  BOOST_TEST(log.joints() == 2u);
  BOOST_TEST(log.at(2, 1) == -4.0);
  BOOST_TEST(log.label[1] == 1);
}

// Training at a log's own rate: 500 Hz logs are cut into windows of 50 samples (100 ms), the
// tensors and the model record the rate, the real-time loop ticks once a sample on windows of 50,
// the header export carries the rate, and a log at another rate is refused naming both.
BOOST_AUTO_TEST_CASE(a_500_hz_log_trains_replays_and_exports_at_its_own_rate) {
  TempDir d;
  const std::string duration = sanitized ? "12" : "40";
  for (const char* s : {"31", "32"})
    BOOST_TEST_REQUIRE(run("cacc-simulate --seed " + std::string(s) + " --rate-hz 500 --duration " +
                           duration + " --out " + d / "s" + s + ".h5")
                           .status == 0);
  const auto log = io::read_log(d / "s31.h5");
  BOOST_TEST(log.sample_rate_hz == 500.0);
  BOOST_TEST_REQUIRE(log.samples() > 1000u);
  BOOST_TEST(log.time_ms[1] - log.time_ms[0] == 2);

  auto r = run("cacc-dataset --logs " + d / "s31.h5" + " " + d / "s32.h5" +
               " --representation profile --test-fraction 0.3 --max-per-class " +
               (sanitized ? "60" : "400") + " --seed 1 --out " + d / "ds.h5");
  BOOST_TEST_REQUIRE(r.status == 0, r.output);
  const auto t = data::read_tensor_dataset(d / "ds.h5");
  BOOST_TEST(t.sample_rate_hz == 500.0);
  BOOST_TEST(t.window_lead == 50);
  // A window is the 50 samples from 50 ms before its decision point to 48 ms after: its profile,
  // recomputed here from the log's samples, is the dataset's.
  BOOST_TEST_REQUIRE(!t.ms.empty());
  const auto& src = io::read_log(t.log[0] == 0 ? d / "s31.h5" : d / "s32.h5");
  const std::size_t first = src.index_at(t.ms[0] - 50), col = src.column(t.joint[0]);
  BOOST_TEST_REQUIRE(src.time_ms[first] == t.ms[0] - 50);
  BOOST_TEST_REQUIRE(src.time_ms[first + 49] == t.ms[0] + 48);
  std::vector<double> w(50);
  for (std::size_t k = 0; k < 50; ++k) w[k] = src.at(first + k, col);
  // (below 1 kHz the profile tapers over the window's own samples: cacc-dataset --taper auto)
  dsp::PreprocessParams own;
  own.taper = dsp::Taper::window;
  BOOST_TEST(t.preprocess == dsp::to_string(own));
  const auto tensor = dsp::make_window_tensor("profile", own);
  std::vector<float> want(tensor->elems());
  tensor->compute(w, want.data());
  BOOST_TEST_REQUIRE(t.shape.size() == want.size());
  double diff = 0;
  for (std::size_t i = 0; i < want.size(); ++i)
    diff = std::max(diff, double(std::abs(t.x[i] - want[i])));
  BOOST_TEST(diff == 0.0);

  r = run("cacc-train --dataset " + d / "ds.h5" +
          " --net profile --epochs 2 --patience 0 --seed 1 --model " + d / "m.h5");
  BOOST_TEST_REQUIRE(r.status == 0, r.output);
  BOOST_TEST(io::read_model_info(d / "m.h5").metadata.at("sample_rate_hz") == "500");
  r = run("cacc-evaluate --model " + d / "m.h5" + " --dataset " + d / "ds.h5" + " --split Test");
  BOOST_TEST(r.status == 0, r.output);
  BOOST_TEST(has(r.output, "accuracy"), r.output);

  // A log's windows at the model's rate: one a sample (every 2 ms), not one a millisecond.
  r = run("cacc-predict --model " + d / "m.h5" + " --input " + d / "s32.h5" +
          " --joint 2 --start 1000 --end 1100 --output " + d / "p");
  BOOST_TEST_REQUIRE(r.status == 0, r.output);
  std::ifstream csv(d / "p/predictions.csv");
  std::string line;
  std::getline(csv, line);
  BOOST_TEST(has(line, ";time_ms;joint;"), line);
  std::size_t rows = 0;
  while (std::getline(csv, line)) ++rows;
  BOOST_TEST(rows == 50u);

  // The real-time loop at 500 Hz: a tick a sample, the first window full after 50 of them.
  std::size_t collisions = 0;
  {
    const auto s32 = io::read_log(d / "s32.h5");
    collisions = eval::collision_episodes(s32.label).size();
    r = run("cacc-replay --log " + d / "s32.h5" + " --model " + d / "m.h5" + " --trace " +
            d / "trace.csv");
    BOOST_TEST_REQUIRE(r.status == 0, r.output);
    BOOST_TEST(has(r.output, " ticks=" + std::to_string(s32.samples()) + " "), r.output);
    BOOST_TEST(has(r.output, "\ncollisions=" + std::to_string(collisions) + " found="), r.output);
    std::ifstream tr(d / "trace.csv");
    std::getline(tr, line);
    std::size_t row = 0, first_classified = SIZE_MAX;
    while (std::getline(tr, line)) {
      BOOST_TEST_REQUIRE(std::stoll(line) == 2 * std::int64_t(row), line); // time_ms
      // time_ms;label;state;joint;class;p_collision, the last three empty before a window is full
      if (first_classified == SIZE_MAX && !line.ends_with(";;")) first_classified = row;
      ++row;
    }
    BOOST_TEST(row == s32.samples());
    BOOST_TEST(first_classified == 49u);
  }
  // Calibration replays the logs through the same loop (whether a point qualifies depends on this
  // two-epoch model; the sweep's table comes first either way).
  r = run("cacc-calibrate --model " + d / "m.h5" + " --logs " + d / "s31.h5" + " " + d / "s32.h5" +
          " --out " + d / "cal.h5" + " --max-false-alarms-per-min 1000 --max-delay-ms 1000");
  BOOST_TEST(has(r.output, "collision_probability;confirm_collision;recall;"), r.output);
  r = run("cacc-export --model " + d / "m.h5" + " --out " + d / "m.hpp");
  BOOST_TEST_REQUIRE(r.status == 0, r.output);
  std::ifstream hpp(d / "m.hpp");
  const std::string header((std::istreambuf_iterator<char>(hpp)), {});
  BOOST_TEST(has(header, "inline constexpr double sample_rate_hz = 500.000000;"), header);
  BOOST_TEST(has(header, "inline constexpr int window_samples = 50;"));
  BOOST_TEST(has(header, "hold_ms = 100, hold_ticks = 50;"));

  // At another rate, the log is refused in one line that says why.
  BOOST_TEST_REQUIRE(run("cacc-simulate --seed 33 --duration 2 --out " + d / "k.h5").status == 0);
  const auto refused = [&](const std::string& args, const std::string& says) {
    const auto q = run(args);
    BOOST_TEST(q.status != 0, args);
    BOOST_TEST(has(q.output, says), q.output);
    BOOST_TEST(lines(q.output) == 1u, q.output);
  };
  refused("cacc-predict --model " + d / "m.h5" + " --input " + d / "k.h5" +
              " --joint 2 --start 100 --end 200 --output " + d / "q",
          "k.h5: sampled at 1000 Hz, but the model's windows are 50 samples at 500 Hz (100 ms); "
          "resample it: cacc-convert --input ");
  refused("cacc-replay --log " + d / "k.h5" + " --model " + d / "m.h5",
          "k.h5: sampled at 1000 Hz, but the model's windows are 50 samples at 500 Hz");
  refused("cacc-dataset --logs " + d / "s31.h5" + " " + d / "k.h5" + " --out " + d / "mixed.h5",
          "k.h5: sampled at 1000 Hz, but the first log's windows are 50 samples at 500 Hz");
  refused("cacc-dataset --logs " + d / "s31.h5" + " --lead 45 --out " + d / "odd.h5",
          "a window lead of 45 ms is not a whole number of samples");
  refused("cacc-simulate --seed 1 --rate-hz 300 --out " + d / "x.h5", "--rate-hz 300");
}

BOOST_AUTO_TEST_SUITE_END()
