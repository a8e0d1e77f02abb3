// A user's own robot end to end (docs/real-robot.md), on simulated logs of the six-joint arm
// (cacc-simulate --arm six): 6 joints, two classes, 100 Hz, from header-less whitespace-separated
// text files, through cacc-convert, cacc-train
// --logs --validation-logs, cacc-replay --logs and cacc-export.
#include "cacc/eval/detection.hpp"
#include "cacc/io/log_file.hpp"
#include "cacc/io/model_file.hpp"
#include "cacc/realtime/recipe.hpp"
#include "cli_common.hpp"

#include <cstdio>
#include <fstream>
#include <sstream>

using namespace cacc;
using namespace cacc::test;

namespace {

bool has(const std::string& s, const std::string& part) {
  return s.find(part) != std::string::npos;
}

/// The log as a header-less text file: time in s, the joints' torques, the label, separated by
/// spaces (a robot's own logger).
void write_text(const io::TorqueLog& log, const std::string& path) {
  std::ofstream f(path);
  char b[64];
  for (std::size_t i = 0; i < log.samples(); ++i) {
    std::snprintf(b, sizeof b, "%.3f", double(log.time_ms[i]) / 1000.0);
    f << b;
    for (std::size_t j = 0; j < log.joints(); ++j) {
      std::snprintf(b, sizeof b, " %.9g", log.at(i, j));
      f << b;
    }
    f << "   " << int(log.label[i]) << "\n";
  }
}

/// The collisions a log's labels hold (runs of Collision).
std::size_t collisions_of(const io::TorqueLog& log) {
  return eval::collision_episodes(log.label).size();
}

} // namespace

BOOST_AUTO_TEST_SUITE(own_robot)

BOOST_AUTO_TEST_CASE(six_joints_two_classes_at_100_hz_from_text_files_to_a_calibrated_loop) {
  TempDir d;
  const std::string seconds = sanitized ? "12" : "40";
  // A six-joint arm simulated at 1 kHz (three classes), written as a robot's text logs.
  for (int s : {31, 32, 33}) {
    const std::string h5 = d / ("s" + std::to_string(s) + ".h5");
    auto r = run("cacc-simulate --arm six --seed " + std::to_string(s) + " --duration " + seconds +
                 " --out " + h5);
    BOOST_TEST_REQUIRE(r.status == 0, r.output);
    write_text(io::read_log(h5), d / ("s" + std::to_string(s) + ".txt"));
    BOOST_TEST_REQUIRE(io::read_log(h5).joints() == 6u);
    // Its six joints, Contact read as No Contact (the robot labels only collisions), resampled
    // to 100 Hz: a 6-joint, two-class, 100 Hz log.
    r = run("cacc-convert --input " + d / ("s" + std::to_string(s) + ".txt") +
            " --no-header --time-column 1 --columns 2 3 4 5 6 7 --label-column 8 "
            "--label-map 1=no_contact --resample-hz 100 --out " +
            d / ("r" + std::to_string(s) + ".h5"));
    BOOST_TEST_REQUIRE(r.status == 0, r.output);
    BOOST_TEST(has(r.output, "6 joints, 100 Hz"), r.output);
    BOOST_TEST(has(r.output, "(two classes)"), r.output);
  }
  // A one-joint network's loop (the shipped ProfileNet, compiled for 7 joints) takes the six
  // joints as they are: 2 s at 1 kHz, every joint every tick.
  {
    const auto r = run("cacc-replay --model " + std::string(CACC_SOURCE_DIR) +
                       "/models/default-image.h5 --log " + d / "s31.h5" + " --end 2000");
    BOOST_TEST_REQUIRE(r.status == 0, r.output);
    BOOST_TEST(has(r.output, "network=ProfileNet"), r.output);
    BOOST_TEST(has(r.output, "ticks=2000"), r.output);
  }
  const auto val = io::read_log(d / "r33.h5");
  BOOST_TEST((val.classes == ClassSet::two));
  BOOST_TEST(val.joints() == 6u);
  for (auto y : val.label) BOOST_TEST_REQUIRE((y == 0 || y == 2));
  BOOST_TEST_REQUIRE(collisions_of(val) > 0u);

  // One command: whole-arm windows of the two training logs, the operating point chosen on the
  // third. (Two epochs: the path, not the figures; the false alarm limit is wide for them.)
  auto r = run("cacc-train --logs " + d / "r31.h5" + " " + d / "r32.h5" + " --validation-logs " +
               d / "r33.h5" +
               " --epochs 2 --ensemble 1 --max-false-alarms-per-min 100000 --model " + d / "m.h5");
  BOOST_TEST_REQUIRE(r.status == 0, r.output);
  BOOST_TEST(has(r.output, "whole-arm windows (6 joints, 100 Hz, 10 samples) of 2 logs"), r.output);
  BOOST_TEST(has(r.output, "operating_point=collision_probability="), r.output);
  const auto info = io::read_model_info(d / "m.h5");
  const ModelRecipe recipe = recipe_of(info.metadata, info.classes, "m.h5");
  BOOST_TEST((recipe.classes == std::vector<std::string>{"No Contact", "Collision"}));
  BOOST_TEST((recipe.joint_ids == std::vector<int>{0, 1, 2, 3, 4, 5}));
  BOOST_TEST(recipe.window.length == 10);
  BOOST_TEST(recipe.window.period_ms == 10);
  BOOST_TEST(recipe.window.lead_ms() == 90); // the decision point: the window's last sample
  BOOST_TEST((recipe.preprocess.taper == dsp::Taper::window));
  BOOST_TEST(recipe.representation == "profile_arm_detrend");
  BOOST_TEST(recipe.operating_point.has_value());
  // 2 x 6 joints + the bin position in, No Contact and Collision out
  BOOST_TEST(has(info.topology, "input(1,129,13)"), info.topology);
  BOOST_TEST(has(info.topology, "dense(2,linear);softmax"), info.topology);

  // Validation logs without a labelled collision are refused before any window is cut. (The
  // Release build's, as the failed calibration below: the sanitizers' CI time has no room.)
  if (!sanitized) {
    io::TorqueLog quiet = val;
    std::fill(quiet.label.begin(), quiet.label.end(), std::uint8_t(0));
    io::write_log(d / "quiet.h5", quiet);
    r = run("cacc-train --logs " + d / "r31.h5" + " " + d / "r32.h5" + " --validation-logs " +
            d / "quiet.h5" + " --epochs 1 --ensemble 1 --model " + d / "q.h5");
    BOOST_TEST(r.status == 1, r.output);
    BOOST_TEST(has(r.output, "error: --validation-logs: " + d / "quiet.h5" +
                                 " holds no labelled collision: the operating point is chosen on "
                                 "them"),
               r.output);
    BOOST_TEST(!has(r.output, "cutting"), r.output);
    BOOST_TEST(!std::filesystem::exists(d / "q.h5"));
  }
  // A run whose calibration fails leaves an earlier model where it was and keeps the trained one
  // beside it, named as what it is. (Torques held constant: the network's output is the same
  // on every window, so no operating point finds a collision without a false alarm.)
  if (!sanitized) {
    io::TorqueLog flat = val;
    for (std::size_t i = 0; i < flat.tau.size(); ++i) flat.tau[i] = 0.5 + double(i % 2) * 1e-9;
    io::write_log(d / "flat.h5", flat);
    std::ofstream(d / "old.h5") << "an earlier model";
    r = run("cacc-train --logs " + d / "r31.h5" + " " + d / "r32.h5" + " --validation-logs " +
            d / "flat.h5" + " --epochs 1 --ensemble 1 --max-false-alarms-per-min 0 --model " +
            d / "old.h5");
    BOOST_TEST(r.status == 1, r.output);
    BOOST_TEST(has(r.output, "no operating point finds a collision of the validation logs at most "
                             "0 false alarms a minute; the trained model is kept as " +
                                 d / "old.uncalibrated.h5" + ", without an operating point"),
               r.output);
    BOOST_TEST(has(r.output, d / "old.h5" + " was not written"), r.output);
    std::ifstream old(d / "old.h5");
    std::string kept;
    std::getline(old, kept);
    BOOST_TEST(kept == "an earlier model");
    const auto u = io::read_model_info(d / "old.uncalibrated.h5");
    BOOST_TEST(!recipe_of(u.metadata, u.classes, "u").operating_point.has_value());
  }

  // Pooled over two logs: a line a log, and the pool is their sum.
  r = run("cacc-replay --model " + d / "m.h5" + " --logs " + d / "r33.h5" + " " + d / "r31.h5");
  BOOST_TEST_REQUIRE(r.status == 0, r.output);
  BOOST_TEST(has(r.output, "network=ProfileArmDetrend6x2Net"), r.output);
  BOOST_TEST(has(r.output, "log=" + d / "r33.h5" + " ticks=" + std::to_string(val.samples()) +
                               " collisions=" + std::to_string(collisions_of(val))),
             r.output);
  BOOST_TEST(has(r.output, "logs=2\n"), r.output);
  const std::size_t total = collisions_of(val) + collisions_of(io::read_log(d / "r31.h5"));
  BOOST_TEST(has(r.output, "collisions=" + std::to_string(total) + " found="), r.output);

  // A log of another joint set (five of the joints) is refused, naming both.
  r = run("cacc-convert --input " + d / "s33.txt" +
          " --no-header --time-column 1 --columns 2 3 4 5 6 --label-column 8 "
          "--label-map 1=no_contact --resample-hz 100 --out " +
          d / "five.h5");
  BOOST_TEST_REQUIRE(r.status == 0, r.output);
  r = run("cacc-replay --model " + d / "m.h5" + " --log " + d / "five.h5");
  BOOST_TEST(r.status != 0);
  BOOST_TEST(has(r.output, "five.h5: 5 joints (0 1 2 3 4); the model's loop "
                           "(ProfileArmDetrend6x2Net) takes 6 (0 1 2 3 4 5)"),
             r.output);
  BOOST_TEST(lines(r.output) == 1u, r.output);
  // ... and trained on: no five-joint network is compiled in, said before any window is cut.
  r = run("cacc-convert --input " + d / "s32.txt" +
          " --no-header --time-column 1 --columns 2 3 4 5 6 --label-column 8 "
          "--label-map 1=no_contact --resample-hz 100 --out " +
          d / "five2.h5");
  BOOST_TEST_REQUIRE(r.status == 0, r.output);
  r = run("cacc-train --logs " + d / "five.h5" + " " + d / "five2.h5" + " --model " + d / "f.h5");
  BOOST_TEST(r.status == 1, r.output);
  BOOST_TEST(has(r.output, "error: --logs: 5 joints, two classes (1x129x11 windows): no --net "
                           "profile_arm_detrend compiled into this program takes them ("),
             r.output);
  BOOST_TEST(has(r.output, "ProfileArmDetrend6x2Net (1x129x13 in, 2 out)"), r.output);
  BOOST_TEST(!has(r.output, "cutting"), r.output);

  // The exported header builds the same network.
  r = run("cacc-export --model " + d / "m.h5" + " --out " + d / "m.hpp");
  BOOST_TEST_REQUIRE(r.status == 0, r.output);
  std::ifstream h(d / "m.hpp");
  std::stringstream text;
  text << h.rdbuf();
  BOOST_TEST(has(text.str(), "ProfileArmDetrend6x2Net"));
  BOOST_TEST(has(text.str(), "taper=window"));
  BOOST_TEST(has(text.str(), "inline constexpr int joints = 6;"));
  // ... and examples/control_loop builds on it as its opening comment says (g++, cacc's include
  // directory, the "link with:" flags) and runs the 6-joint loop at 100 Hz (3 s, paced; whether
  // a two-epoch model finds the example's impact is not the question here).
  if (!sanitized) {
    const std::string t = text.str(), key = "// link with: ";
    const auto at = t.find(key);
    BOOST_TEST_REQUIRE(at != std::string::npos);
    const std::string flags = t.substr(at + key.size(), t.find('\n', at) - at - key.size());
    r = run("sh -c 'g++ -std=c++20 -O1 -I" + std::string(CACC_SOURCE_DIR) + "/include -I" +
            d.path.string() + " -DCACC_MODEL_HEADER=\"<m.hpp>\" " + std::string(CACC_SOURCE_DIR) +
            "/examples/control_loop/main.cpp " + flags + " -o " + d / "loop" + "'");
    BOOST_TEST_REQUIRE(r.status == 0, r.output);
    r = run("sh -c '" + d / "loop" + " 300 1000000'");
    BOOST_TEST(has(r.output, "ticks=300 max_tick_us="), r.output);
    // --torques: the validation log's torques, a line a tick, through the exported header's
    // loop: it changes state on exactly the ticks where cacc-replay's loop does (its trace).
    {
      std::ofstream t(d / "val.tau");
      char b[32];
      for (std::size_t i = 0; i < val.samples(); ++i) {
        for (std::size_t j = 0; j < 6; ++j) {
          std::snprintf(b, sizeof b, "%s%.17g", j ? "," : "", val.at(i, j));
          t << b;
        }
        t << "\n";
      }
    }
    r = run("sh -c '" + d / "loop" + " --torques " + d / "val.tau" + " 1000000'");
    BOOST_TEST_REQUIRE(r.status == 0, r.output);
    BOOST_TEST(has(r.output, "ticks=" + std::to_string(val.samples()) + " max_tick_us="), r.output);
    std::vector<long> loop_changes, replay_changes;
    {
      std::istringstream in(r.output);
      for (std::string l; std::getline(in, l);)
        if (l.rfind("tick ", 0) == 0) loop_changes.push_back(std::stol(l.substr(5)));
    }
    const auto tr = run("cacc-replay --model " + d / "m.h5" + " --log " + d / "r33.h5" +
                        " --trace " + d / "trace.csv");
    BOOST_TEST_REQUIRE(tr.status == 0, tr.output);
    {
      std::ifstream in(d / "trace.csv");
      std::string l;
      std::getline(in, l); // the header
      int last = 0;
      for (long tick = 0; std::getline(in, l); ++tick) {
        const auto a = l.find(';'), b = l.find(';', a + 1);
        const int st = std::stoi(l.substr(b + 1, l.find(';', b + 1) - b - 1));
        if (st != last) replay_changes.push_back(tick), last = st;
      }
    }
    BOOST_TEST(loop_changes == replay_changes);
    // A line that is not 6 numbers: one line naming the file and the line.
    std::ofstream(d / "bad.tau") << "1,2,3,4,5,6\n1,2,x\n";
    r = run("sh -c '" + d / "loop" + " --torques " + d / "bad.tau" + "'");
    BOOST_TEST(r.status == 1);
    BOOST_TEST(has(r.output, "bad.tau line 2: not 6 numbers"), r.output);
  }
}

// The apps compile the whole-arm network for 6 and 7 joints, three classes and two: cacc-train
// --logs picks the member that fits the logs, and the loop runs it. (One epoch each: the path.)
BOOST_AUTO_TEST_CASE(the_apps_train_and_run_six_and_seven_joint_arms_with_two_classes_or_three) {
  TempDir d;
  for (int s : {1, 2}) {
    const std::string n = std::to_string(s);
    // Six joints, three classes: the simulator's own 100 Hz logs of the six-joint arm.
    auto r = run("cacc-simulate --arm six --seed 3" + n + " --rate-hz 100 --out " +
                 d / ("six" + n + ".h5"));
    BOOST_TEST_REQUIRE(r.status == 0, r.output);
    // Seven joints, two classes: the seven-joint arm's logs as text, Contact read as No Contact
    // (the Release build's: under the sanitizers the six-joint arm runs the same code).
    if (sanitized) continue;
    r = run("cacc-simulate --seed 4" + n + " --rate-hz 100 --out " + d / ("s" + n + ".h5"));
    BOOST_TEST_REQUIRE(r.status == 0, r.output);
    write_text(io::read_log(d / ("s" + n + ".h5")), d / ("s" + n + ".txt"));
    r = run("cacc-convert --input " + d / ("s" + n + ".txt") +
            " --no-header --time-column 1 --columns 2 3 4 5 6 7 8 --label-column 9 "
            "--label-map 1=no_contact --out " +
            d / ("seven" + n + ".h5"));
    BOOST_TEST_REQUIRE(r.status == 0, r.output);
    BOOST_TEST(has(r.output, "7 joints, 100 Hz"), r.output);
    BOOST_TEST(has(r.output, "(two classes)"), r.output);
  }
  struct Case {
    const char *arm, *network, *input, *output;
  };
  for (const Case c :
       {Case{"six", "ProfileArmDetrend6Net", "input(1,129,13)", "dense(3,linear)"},
        Case{"seven", "ProfileArmDetrend7x2Net", "input(1,129,15)", "dense(2,linear)"}}) {
    const std::string arm = c.arm, model = d / (arm + "-m.h5");
    if (sanitized && arm == "seven") continue;
    // One epoch, validation on the second log: the path, not the figures.
    auto r = run("cacc-train --logs " + d / (arm + "1.h5") + " " + d / (arm + "2.h5") +
                 " --epochs 1 --ensemble 1 --model " + model);
    BOOST_TEST_REQUIRE(r.status == 0, r.output);
    const auto info = io::read_model_info(model);
    BOOST_TEST(has(info.topology, c.input), info.topology);
    BOOST_TEST(has(info.topology, c.output), info.topology);
    r = run("cacc-replay --model " + model + " --log " + d / (arm + "2.h5"));
    BOOST_TEST_REQUIRE(r.status == 0, r.output);
    BOOST_TEST(has(r.output, std::string("network=") + c.network + " "), r.output);
    BOOST_TEST(has(r.output, "schedule=whole-arm"), r.output);
  }
  // One log: the validation part, whole logs, would take all of it; said in one line. Without a
  // validation part every window trains.
  auto r = run("cacc-train --logs " + d / "six1.h5" + " --epochs 1 --ensemble 1 --model " +
               d / "one.h5");
  BOOST_TEST(r.status == 1, r.output);
  BOOST_TEST(has(r.output, "--logs: one log, and the validation part holds out whole logs"),
             r.output);
  BOOST_TEST(lines(r.output) == 1u, r.output);
  BOOST_TEST(!std::filesystem::exists(d / "one.h5"));
  r = run("cacc-train --logs " + d / "six1.h5" + " " + d / "six2.h5" +
          " --validation-fraction 0 --epochs 1 --ensemble 1 --model " + d / "all.h5");
  BOOST_TEST_REQUIRE(r.status == 0, r.output);
  const auto at = r.output.find("cutting ");
  BOOST_TEST_REQUIRE(at != std::string::npos, r.output);
  const std::string windows = r.output.substr(at + 8, r.output.find(' ', at + 8) - at - 8);
  BOOST_TEST(has(r.output, "\nmodel: " + windows + " training samples, 0 validation\n"), r.output);
}

BOOST_AUTO_TEST_SUITE_END()
