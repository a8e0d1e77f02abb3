// cacc-replay: the real-time loop over a log, its report keys and its detection counts.
#include "cacc/io/log_file.hpp"
#include "cacc/io/model_file.hpp"
#include "cacc/models/profile.hpp"
#include "cli_common.hpp"

#include <opencv2/imgcodecs.hpp>

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <initializer_list>
#include <sstream>

using namespace cacc;
using namespace cacc::test;
namespace fs = std::filesystem;

BOOST_AUTO_TEST_SUITE(cacc_replay)

BOOST_AUTO_TEST_CASE(reports_every_key_and_allocates_nothing_in_the_loop) {
  TempDir d;
  BOOST_TEST_REQUIRE(run("cacc-simulate --seed 9 --out " + d / "s.h5").status == 0);
  // A few seconds around the log's collision (the whole log is slow in the sanitizer build), with
  // the shipped model: the whole arm every tick, at the operating point it records.
  std::int64_t onset = 0;
  for (const auto& e : io::read_log(d / "s.h5").events)
    if (e.cls == 2) onset = e.start_ms;
  BOOST_TEST_REQUIRE(onset > 2000);
  const std::int64_t before = sanitized ? 1000 : 2000, after = sanitized ? 500 : 1000;
  BOOST_TEST_REQUIRE(run("cacc-simulate --seed 10 --out " + d / "fit.h5").status == 0);
  const auto r = run("cacc-replay --log " + d / "s.h5" + " --start " +
                     std::to_string(onset - before) + " --end " + std::to_string(onset + after) +
                     " --baseline-train-logs " + d / "fit.h5" + " --trace " + d / "trace.csv");
  BOOST_TEST_REQUIRE(r.status == 0, r.output);
  for (const char* k : {"tick_latency_us p50=", "deadline_misses=", "heap_allocations_in_loop=0\n",
                        "\ndetection_delay_ms median=", "\ncollision_recall=",
                        "\nfalse_alarms_per_min=", "\ncollisions=1 found=", "window_accuracy=",
                        "baseline_detection_delay_ms median=", "baseline_collision_recall=",
                        "baseline_false_alarms_per_min=", "method=observer_time_varying",
                        "network=ProfileArmDetrendNet", "schedule=whole-arm", " source=model\n"})
    BOOST_TEST(r.output.find(k) != std::string::npos, k << " not in\n" << r.output);
  const std::size_t ticks = std::size_t(before + after);
  BOOST_TEST(r.output.find(" ticks=" + std::to_string(ticks) + " ") != std::string::npos,
             r.output); // the range only
  char minutes[48];
  std::snprintf(minutes, sizeof minutes, " minutes=%.3f\n", double(ticks) / 60000.0);
  BOOST_TEST(r.output.find(minutes) != std::string::npos, r.output);

  // The trace: one row a tick, the labels of the log, states and classes in range.
  std::ifstream tr(d / "trace.csv");
  std::string line;
  std::getline(tr, line);
  BOOST_TEST(line == "time_ms;label;state;joint;class;p_collision;baseline_state");
  std::size_t rows = 0, collision_rows = 0;
  while (std::getline(tr, line)) {
    std::vector<std::string> f;
    std::stringstream ss(line);
    for (std::string x; std::getline(ss, x, ';');) f.push_back(x);
    BOOST_TEST_REQUIRE(f.size() >= 6u, line);
    BOOST_TEST(std::stoll(f[0]) == onset - before + std::int64_t(rows));
    collision_rows += std::stoi(f[1]) == 2;
    BOOST_TEST((f[2] == "0" || f[2] == "1" || f[2] == "2"), line);
    ++rows;
  }
  BOOST_TEST(rows == ticks);
  BOOST_TEST(collision_rows > 0u);
  const auto bad = run("cacc-replay --log " + d / "s.h5" + " --columns 0 1");
  BOOST_TEST(bad.status != 0);
  // The shipped model reads joints 1..7 by id: a log of two joints is another arm, refused
  // naming both joint sets.
  BOOST_TEST(bad.output.find("s.h5: 2 joints (1 2); the model's loop (ProfileArmDetrendNet) takes "
                             "7 (1 2 3 4 5 6 7)") != std::string::npos,
             bad.output);

  // --rt-priority: the paced loop at SCHED_FIFO with its memory locked where the machine gives
  // the rights (chrt says), and refused before the first tick, naming the missing right, where it
  // does not (here: as nobody with a locked-memory limit of 0).
  const std::string paced = "cacc-replay --log " + d / "s.h5" + " --start " +
                            std::to_string(onset - 300) + " --end " + std::to_string(onset) +
                            " --realtime --rt-priority 10 --cpu 0";
  const auto unpaced = run("cacc-replay --log " + d / "s.h5" + " --rt-priority 10");
  BOOST_TEST(unpaced.status != 0);
  BOOST_TEST(unpaced.output.find("--rt-priority requires --realtime") != std::string::npos,
             unpaced.output);
  const bool may_fifo = std::system("chrt -f 10 true > /dev/null 2>&1") == 0;
  if (may_fifo && !sanitized) { // the sanitizers' shadow memory is no memory to lock
    const auto rt = run(paced);
    BOOST_TEST_REQUIRE(rt.status == 0, rt.output);
    for (const char* k : {"mode=realtime",
                          "\nrealtime policy=SCHED_FIFO priority=10 cpu=0 "
                          "memory_locked=1\n",
                          "heap_allocations_in_loop=0\n"})
      BOOST_TEST(rt.output.find(k) != std::string::npos, k << " not in\n" << rt.output);
  }
  const bool root = ::geteuid() == 0 && std::system("setpriv --version > /dev/null 2>&1") == 0;
  if (root || !may_fifo) {
    const auto refused =
        run(root ? "sh -c \"ulimit -l 0 && exec setpriv --reuid=65534 --regid=65534 "
                   "--clear-groups " +
                       std::string(CACC_BIN_DIR) + "/" + paced + "\""
                 : paced);
    BOOST_TEST(refused.status == 1, refused.output);
    BOOST_TEST(refused.output.find("cacc-replay: error: --rt-priority 10: ") != std::string::npos,
               refused.output);
    // ASan makes mlockall a no-op, so there the priority is what is refused.
    if (root)
      BOOST_TEST(refused.output.find(
                     sanitized ? "SCHED_FIFO priority 10 needs root, CAP_SYS_NICE"
                               : "locking the process's memory needs CAP_IPC_LOCK or a "
                                 "locked-memory limit above its size (ulimit -l is 0 KiB") !=
                     std::string::npos,
                 refused.output);
    BOOST_TEST(refused.output.find("tick_latency_us") == std::string::npos, refused.output);
  }
}

BOOST_AUTO_TEST_SUITE_END()

BOOST_AUTO_TEST_SUITE(cacc_replay_detection)

namespace {

/// A copy of the ProfileNet fixture that calls every window `cls` with certainty: its last dense
/// layer's kernel is zero and its bias puts 30 on the class.
std::string constant_model(const TempDir& d, const std::string& name, int cls,
                           const std::string& operating_point = "") {
  auto m = io::load_model(test::fixture("profile_net.model.h5"), models::ProfileNet::topology());
  // The last layer with weights (kernel, bias): the output layer.
  auto& last = *std::find_if(m.weights.layers.rbegin(), m.weights.layers.rend(),
                             [](const LayerWeights& l) { return l.arrays.size() == 2; });
  BOOST_TEST_REQUIRE(last.arrays[1].size() == 3u);
  std::fill(last.arrays[0].begin(), last.arrays[0].end(), 0.0f);
  last.arrays[1] = {0, 0, 0};
  last.arrays[1][std::size_t(cls)] = 30;
  auto md = m.info.metadata;
  md["representation"] = "profile";
  if (!operating_point.empty()) md["operating_point"] = operating_point;
  io::save_model(d / name, models::ProfileNet::topology(), m.weights, m.info.classes, md);
  return d / name;
}

/// 3 000 ticks of 7 quiet joints at 1 kHz from t = 10 000 ms, one collision labelled on ticks
/// [2000, 2040).
std::string one_collision_log(const TempDir& d) {
  io::TorqueLog log;
  log.joint_ids = {1, 2, 3, 4, 5, 6, 7};
  log.joint_names.assign(7, "j");
  for (std::size_t i = 0; i < 3000; ++i) {
    log.time_ms.push_back(10000 + std::int64_t(i));
    log.label.push_back(i >= 2000 && i < 2040 ? 2 : 0);
    for (std::size_t j = 0; j < 7; ++j)
      log.tau.push_back(0.1 * std::sin(0.01 * double(i * (j + 1))));
  }
  io::write_log(d / "one.h5", log);
  return d / "one.h5";
}

} // namespace

// Detection lines against answers worked out by hand from the rules (docs/realtime.md): a model
// that never calls Collision finds nothing and raises nothing; one that always does is in
// Collision from its first confirmed tick (tick 100: the first full window at tick 99, confirmed
// by the second, every joint every tick), so it finds the collision at its onset (delay 0) and
// raises exactly one alarm, at tick 100, over 0.05 minutes.
BOOST_AUTO_TEST_CASE(constant_models_give_the_answers_worked_out_by_hand) {
  TempDir d;
  const std::string log = one_collision_log(d);
  // The model's one class, and the lines worked out for it.
  const auto replay = [&](const std::string& name, int cls,
                          std::initializer_list<const char*> want) {
    const auto r = run("cacc-replay --log " + log + " --model " +
                       constant_model(d, name + ".h5", cls) + " --trace " + d / (name + ".csv"));
    BOOST_TEST_REQUIRE(r.status == 0, r.output);
    for (const char* k : want)
      BOOST_TEST(r.output.find(k) != std::string::npos, k << " not in\n" << r.output);
  };
  replay("never", 0,
         {"\ndetection_delay_ms median=nan p95=nan\n", "\ncollision_recall=0.0000\n",
          "\nfalse_alarms_per_min=0.000\n",
          "\ncollisions=1 found=0 false_alarms=0 minutes=0.050\n"});
  replay("always", 2,
         {"\ndetection_delay_ms median=0.0 p95=0.0\n", "\ncollision_recall=1.0000\n",
          "\nfalse_alarms_per_min=20.000\n",
          "\ncollisions=1 found=1 false_alarms=1 minutes=0.050\n"});
  // The trace shows the state the answers were worked out from.
  std::ifstream tr(d / "always.csv");
  std::string line;
  std::getline(tr, line);
  std::vector<std::string> states;
  while (std::getline(tr, line)) {
    std::stringstream ss(line);
    std::string f[3];
    for (auto& x : f) std::getline(ss, x, ';');
    states.push_back(f[2]);
  }
  BOOST_TEST_REQUIRE(states.size() == 3000u);
  BOOST_TEST(states[99] == "0");
  BOOST_TEST(states[100] == "2");
  BOOST_TEST(std::count(states.begin(), states.end(), "2") == 2900);
  // The collision's label with a 2-sample hole (ticks 2020, 2021): two collisions as labelled,
  // one with --merge-gap-ms 3 (its samples 2019 and 2022 are 3 ms apart), two again with 2.
  io::TorqueLog split = io::read_log(log);
  split.label[2020] = split.label[2021] = 0;
  io::write_log(d / "split.h5", split);
  for (const auto& [flag, want] : std::initializer_list<std::pair<const char*, const char*>>{
           {"", "\ncollisions=2 found=0"},
           {" --merge-gap-ms 3", "\ncollisions=1 found=0"},
           {" --merge-gap-ms 2", "\ncollisions=2 found=0"}}) {
    const auto r = run("cacc-replay --log " + d / "split.h5" + " --model " + d / "never.h5" + flag);
    BOOST_TEST(r.output.find(want) != std::string::npos, flag << ":\n" << r.output);
  }
}

// The operating point travels with the model: the always-Collision model, confirming a Collision
// only after 50 windows, is in Collision from tick 148 (the first full window at tick 99, the
// 50th at 148), 2852 ticks; a flag overrides the model (2 windows: 2900 ticks, as above).
BOOST_AUTO_TEST_CASE(the_model_s_operating_point_is_used_unless_a_flag_overrides_it) {
  TempDir d;
  const std::string log = one_collision_log(d);
  const std::string point = "collision_probability=0.5;confirm_contact=3;confirm_collision=50;"
                            "hold_ms=100";
  const std::string model = constant_model(d, "op.h5", 2, point);
  auto collision_ticks = [&](const std::string& flags, const std::string& want) {
    const auto r =
        run("cacc-replay --log " + log + " --model " + model + flags + " --trace " + d / "t.csv");
    BOOST_TEST_REQUIRE(r.status == 0, r.output);
    BOOST_TEST(r.output.find(want) != std::string::npos, want << " not in\n" << r.output);
    std::ifstream tr(d / "t.csv");
    std::string line;
    std::getline(tr, line);
    long n = 0, first = -1, i = 0;
    for (; std::getline(tr, line); ++i) {
      const bool c = line.substr(line.find(';', line.find(';') + 1) + 1, 2) == "2;";
      n += c;
      if (c && first < 0) first = i;
    }
    return std::pair{first, n};
  };
  BOOST_TEST((collision_ticks("", "\noperating_point=" + point + " source=model\n") ==
              std::pair{148L, 2852L}));
  BOOST_TEST((collision_ticks(" --confirm-collision 2",
                              "\noperating_point=collision_probability=0.5;confirm_contact=3;"
                              "confirm_collision=2;hold_ms=100 source=model+flags\n") ==
              std::pair{100L, 2900L}));
  // cacc-export writes it as constants for a control loop built without file I/O.
  BOOST_TEST_REQUIRE(run("cacc-export --model " + model + " --out " + d / "op.hpp").status == 0);
  std::ifstream h(d / "op.hpp");
  const std::string header((std::istreambuf_iterator<char>(h)), {});
  for (const char* want :
       {"has_operating_point = true;", "collision_probability = 0.500000000f;",
        "confirm_contact = 3, confirm_collision = 50, hold_ms = 100, hold_ticks = 100;"})
    BOOST_TEST(header.find(want) != std::string::npos, want);
  // A model whose operating point cannot run is refused when it is loaded.
  const auto bad = run("cacc-replay --log " + log + " --model " +
                       constant_model(d, "bad.h5", 2, "confirm_collision=0"));
  BOOST_TEST(bad.status != 0);
  BOOST_TEST(lines(bad.output) == 1u, bad.output);
  BOOST_TEST(bad.output.find("bad.h5: confirm_collision 0 is not in 1..100000") !=
                 std::string::npos,
             bad.output);
}

// cacc-calibrate on the always-Collision model: every candidate finds the collision at delay 0
// and raises one alarm (its first Collision state, ticks before the collision) in 0.05 minutes:
// 20 a minute. Under a limit of 0.5 none qualifies; under 25 all tie, and the rule picks the
// highest threshold with the fewest confirmations. cacc-replay then reports, with the model's new
// operating point, exactly what cacc-calibrate reported for it.
BOOST_AUTO_TEST_CASE(cacc_calibrate_chooses_by_the_stated_rule_and_replay_agrees) {
  TempDir d;
  const std::string log = one_collision_log(d), model = constant_model(d, "always.h5", 2);
  auto r = run("cacc-calibrate --model " + model + " --logs " + log + " --out " + d / "m2.h5");
  BOOST_TEST(r.status == 1, r.output);
  BOOST_TEST(r.output.find("0.900;5;1.0000;20.000;0.0;0.0\n") != std::string::npos, r.output);
  BOOST_TEST(r.output.find("no operating point meets --max-false-alarms-per-min 0.5 and "
                           "finds a collision on these logs") != std::string::npos,
             r.output);
  BOOST_TEST(!fs::exists(d / "m2.h5"));
  r = run("cacc-calibrate --model " + model + " --logs " + log + " " + log + " --out " +
          d / "m2.h5" + " --max-false-alarms-per-min 25");
  BOOST_TEST_REQUIRE(r.status == 0, r.output);
  const std::string point =
      "collision_probability=0.999;confirm_contact=3;confirm_collision=1;hold_ms=100";
  BOOST_TEST(r.output.find("\noperating_point=" + point + "\n") != std::string::npos, r.output);
  BOOST_TEST(r.output.find("\ncollision_recall=1.0000 false_alarms_per_min=20.000 "
                           "delay_median_ms=0.0 collisions=2 found=2 false_alarms=2 "
                           "minutes=0.100\n") != std::string::npos,
             r.output);
  const cv::Mat png = cv::imread(d / "m2.png");
  BOOST_TEST(png.cols == 900);
  // --start / --end: the slice [11500, 13000) ms of the log (10 000-12 999 ms) only, half its
  // 0.05 minutes: the same alarm before the collision, now 40 a minute.
  r = run("cacc-calibrate --model " + model + " --logs " + log +
          " --start 11500 --end 13000 --out " + d / "m4.h5" + " --max-false-alarms-per-min 50");
  BOOST_TEST_REQUIRE(r.status == 0, r.output);
  BOOST_TEST(r.output.find("\ncollision_recall=1.0000 false_alarms_per_min=40.000 "
                           "delay_median_ms=0.0 collisions=1 found=1 false_alarms=1 "
                           "minutes=0.025\n") != std::string::npos,
             r.output);
  const auto replay = run("cacc-replay --log " + log + " --model " + d / "m2.h5");
  BOOST_TEST_REQUIRE(replay.status == 0, replay.output);
  for (const std::string& want :
       {"\noperating_point=" + point + " source=model\n",
        std::string("\ncollision_recall=1.0000\n"), std::string("\nfalse_alarms_per_min=20.000\n")})
    BOOST_TEST(replay.output.find(want) != std::string::npos, want << " not in\n" << replay.output);
  // Bad requests: one line each, nothing written.
  for (const auto& [args, want] : std::initializer_list<std::pair<std::string, std::string>>{
           {"--model " + model + " --logs " + d / "none.h5" + " --out " + d / "m3.h5", "none.h5"},
           {"--model " + model + " --logs " + log + " --out " + d / "no/dir/m3.h5", "cannot write"},
           {"--model " + model + " --logs " + log + " --out " + d / "m3.h5" + " --max-delay-ms nan",
            "--max-delay-ms: 'nan' is not a finite number"}}) {
    const auto b = run("cacc-calibrate " + args);
    BOOST_TEST(b.status != 0, args);
    BOOST_TEST(lines(b.output) == 1u, args << ":\n" << b.output);
    BOOST_TEST(b.output.find(want) != std::string::npos, args << ":\n" << b.output);
    BOOST_TEST(!fs::exists(d / "m3.h5"));
  }
}

// cacc-mine on the constant models, answers worked out by hand: a 3 000-tick log (collision on
// ticks [2000, 2040), a contact on [500, 700)), centred windows (decision point 49 ticks before
// the window's last sample), every joint every tick from tick 99: decision points 50..2950. The
// always-Collision model's false alarms are the decision points at least 201 ms from the
// collision, [50, 1799] and [2240, 2950], 2 461 of them on each of 7 joints; the never-Collision
// model misses the collision's 40 decision points on each joint. cacc-dataset adds the missed
// windows to Train again, labelled Collision, as often as --hard-repeat says.
BOOST_AUTO_TEST_CASE(cacc_mine_lists_what_a_model_gets_wrong_and_cacc_dataset_adds_it) {
  TempDir d;
  io::TorqueLog log = io::read_log(one_collision_log(d));
  for (std::size_t i = 500; i < 700; ++i) log.label[i] = 1;
  io::write_log(d / "log.h5", log);
  const std::string always = constant_model(d, "always.h5", 2),
                    never = constant_model(d, "never.h5", 0);
  auto r =
      run("cacc-mine --model " + always + " --logs " + d / "log.h5" + " --out " + d / "always.csv");
  BOOST_TEST_REQUIRE(r.status == 0, r.output);
  BOOST_TEST(r.output.find("\nhard_examples=17227 false_alarm_windows=17227 missed_windows=0 "
                           "logs=1\n") != std::string::npos,
             r.output);
  r = run("cacc-mine --model " + never + " --logs " + d / "log.h5" + " --out " + d / "never.csv" +
          " --margin-ms 0");
  BOOST_TEST_REQUIRE(r.status == 0, r.output);
  BOOST_TEST(r.output.find("1/1 " + d / "log.h5" +
                           ": false_alarm_windows=0 missed_windows=280\n") != std::string::npos,
             r.output);
  std::ifstream csv(d / "never.csv");
  std::string line;
  std::getline(csv, line);
  BOOST_TEST(line == "log;decision_ms;joint;label;p_collision;kind");
  std::getline(csv, line);
  BOOST_TEST(line.starts_with(d / "log.h5" + ";12000;1;2;"), line); // first tick, then joint
  BOOST_TEST(line.ends_with(";missed"), line);
  // Every window at most 5 a class, and the 280 missed ones twice more.
  r = run("cacc-dataset --logs " + d / "log.h5" + " --out " + d / "ds.h5" +
          " --representation profile --split-by log --test-fraction 0 --max-per-class 5 "
          "--hard-examples " +
          d / "never.csv" + " --hard-repeat 2");
  BOOST_TEST_REQUIRE(r.status == 0, r.output);
  BOOST_TEST(r.output.find(": 575 windows\n  hard examples: 280 listed, 0 outside Train left out, "
                           "the rest added 2 times\n") != std::string::npos,
             r.output);
  BOOST_TEST(r.output.find("Collision 565") != std::string::npos, r.output);
  // In the thesis format a window listed again is one image and a row per listing: 3 hard
  // windows 3 times each beside 2 windows a class.
  {
    std::ifstream all(d / "never.csv");
    std::string text, l;
    for (int k = 0; k < 4 && std::getline(all, l); ++k) text += l + "\n";
    d.write("three.csv", text);
  }
  r = run("cacc-dataset --logs " + d / "log.h5" + " --out " + d / "thesis" +
          " --split-by log --test-fraction 0 --max-per-class 2 --hard-examples " + d / "three.csv" +
          " --hard-repeat 3");
  BOOST_TEST_REQUIRE(r.status == 0, r.output);
  std::ifstream train_csv(d / "thesis/Train.csv");
  long rows = -1;
  for (std::string l; std::getline(train_csv, l);) ++rows;
  BOOST_TEST(rows == 6 + 9);
  long images = 0;
  for (const auto& e : fs::recursive_directory_iterator(d / "thesis/Train"))
    images += e.path().extension() == ".png";
  BOOST_TEST(images == 6 + 3);
  // A list of another log's windows, or a damaged one, is refused before the work.
  for (const auto& [list, want] : std::initializer_list<std::pair<std::string, std::string>>{
           {"other.csv", "other.csv: /elsewhere/x.h5 is not one of --logs"},
           {"bad.csv", "bad.csv line 2: kind 'hit' is not false_alarm or missed"},
           {"none.csv", "none.csv: cannot open"}}) {
    d.write("other.csv", "log;decision_ms;joint;label;p_collision;kind\n"
                         "/elsewhere/x.h5;12000;1;2;0;missed\n");
    d.write("bad.csv",
            "log;decision_ms;joint;label;p_collision;kind\n" + d / "log.h5" + ";12000;1;2;0;hit\n");
    const auto b = run("cacc-dataset --logs " + d / "log.h5" + " --out " + d / "ds2.h5" +
                       " --representation profile --hard-examples " + d / list);
    BOOST_TEST(b.status != 0, list);
    BOOST_TEST(lines(b.output) == 1u, b.output);
    BOOST_TEST(b.output.find(want) != std::string::npos, b.output);
    BOOST_TEST(!fs::exists(d / "ds2.h5"));
  }
  // cacc-mine: bad requests in one line, nothing written.
  for (const auto& [args, want] : std::initializer_list<std::pair<std::string, std::string>>{
           {"--model " + never + " --logs " + d / "none.h5" + " --out " + d / "m.csv", "none.h5"},
           {"--model " + never + " --logs " + d / "log.h5" + " --out " + d / "no/dir/m.csv",
            "cannot write"},
           {"--model " + d / "none.h5" + " --logs " + d / "log.h5" + " --out " + d / "m.csv",
            "none.h5"},
           {"--model " + never + " --logs " + d / "log.h5" + " --out " + d / "m.csv" +
                " --false-alarm-probability 0",
            "--false-alarm-probability must be in (0, 1]"}}) {
    const auto b = run("cacc-mine " + args);
    BOOST_TEST(b.status != 0, args);
    BOOST_TEST(lines(b.output) == 1u, args << ":\n" << b.output);
    BOOST_TEST(b.output.find(want) != std::string::npos, args << ":\n" << b.output);
    BOOST_TEST(!fs::exists(d / "m.csv"));
  }
}

// cacc-ensemble joins models into one whose probabilities are their mean, worked out by hand:
// two always-Collision models and a never-Collision one give every window a Collision
// probability of 2/3, so the loop is in Collision as the always model is at a threshold of 0.6
// (one alarm, the collision found at its onset) and never at 0.7.
BOOST_AUTO_TEST_CASE(cacc_ensemble_joins_models_into_their_mean) {
  TempDir d;
  const std::string log = one_collision_log(d), always = constant_model(d, "always.h5", 2),
                    never = constant_model(d, "never.h5", 0, "confirm_collision=3");
  auto r = run("cacc-ensemble --models " + never + " " + always + " " + always + " --out " +
               d / "ens.h5");
  BOOST_TEST_REQUIRE(r.status == 0, r.output);
  BOOST_TEST(r.output.find("members=3 network=ProfileNet\n") != std::string::npos, r.output);
  const auto m = io::load_model(d / "ens.h5", models::ProfileNet::topology());
  BOOST_TEST(m.members() == 3);
  BOOST_TEST(!m.info.metadata.count("operating_point")); // the mean needs its own calibration
  for (const auto& [threshold, want] : std::initializer_list<std::pair<const char*, const char*>>{
           {"0.6", "\ncollisions=1 found=1 false_alarms=1 minutes=0.050\n"},
           {"0.7", "\ncollisions=1 found=0 false_alarms=0 minutes=0.050\n"}}) {
    const auto replay = run("cacc-replay --log " + log + " --model " + d / "ens.h5" +
                            " --collision-probability " + threshold);
    BOOST_TEST_REQUIRE(replay.status == 0, replay.output);
    BOOST_TEST(replay.output.find(want) != std::string::npos, threshold << ":\n" << replay.output);
  }
  // An ensemble given joins with its members: 3 + 1.
  r = run("cacc-ensemble --models " + d / "ens.h5" + " " + never + " --out " + d / "ens4.h5");
  BOOST_TEST_REQUIRE(r.status == 0, r.output);
  BOOST_TEST(io::load_model(d / "ens4.h5", models::ProfileNet::topology()).members() == 4);
  // Other inputs or another network are refused naming the file; nothing is written.
  auto other = io::load_model(never, models::ProfileNet::topology());
  auto md = other.info.metadata;
  md["window_lead"] = "90";
  io::save_model(d / "lead90.h5", models::ProfileNet::topology(), other, md);
  md = other.info.metadata;
  md["representation"] = "profile_abs";
  io::save_model(d / "abs.h5", models::ProfileNet::topology(), other, md);
  for (const auto& [args, want] : std::initializer_list<std::pair<std::string, std::string>>{
           {"--models " + always + " " + d / "lead90.h5",
            "lead90.h5: its window is 100 samples, lead 90 ms, 1000 Hz, "},
           {"--models " + always + " " + d / "abs.h5", "abs.h5: its representation is profile_abs"},
           {"--models " + always + " " + test::fixture("thesis_net.model.h5"),
            "thesis_net.model.h5: another network than"},
           {"--models " + always, "--models: give 2 or more models"},
           {"--models " + always + " " + d / "none.h5", "none.h5"}}) {
    const auto b = run("cacc-ensemble " + args + " --out " + d / "bad.h5");
    BOOST_TEST(b.status != 0, args);
    BOOST_TEST(lines(b.output) == 1u, args << ":\n" << b.output);
    BOOST_TEST(b.output.find(want) != std::string::npos, args << ":\n" << b.output);
    BOOST_TEST(!fs::exists(d / "bad.h5"));
  }
}

BOOST_AUTO_TEST_CASE(outputs_and_baseline_logs_are_checked_before_the_replay) {
  TempDir d;
  const std::string log = one_collision_log(d), model = constant_model(d, "n.h5", 0);
  struct Case {
    std::string args, message;
  } cases[] = {
      {" --trace " + d / "no/dir/t.csv", "no/dir/t.csv: cannot write there"},
      {" --trace " + d.str(), "is a directory"},
      {" --baseline-train-logs " + d / "none.h5", "none.h5"},
      {" --collision-probability nan", "--collision-probability: 'nan' is not a finite number"},
      // 50 samples: no window is ever complete (it reported collision_recall=1).
      {" --start 12000 --end 12050",
       "50 samples replayed, fewer than one window of 100: nothing would be classified"},
  };
  for (const auto& c : cases) {
    const auto r = run("cacc-replay --log " + log + " --model " + model + c.args);
    BOOST_TEST(r.status != 0, c.args);
    BOOST_TEST(lines(r.output) == 1u, c.args << " printed:\n" << r.output);
    BOOST_TEST(r.output.find(c.message) != std::string::npos, c.args << " printed: " << r.output);
    BOOST_TEST(r.output.find("tick_latency_us") == std::string::npos, c.args);
  }
}

BOOST_AUTO_TEST_SUITE_END()
