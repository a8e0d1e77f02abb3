// What the programs do with a user's files and output streams (docs/reliability.md): refuse, in
// one line and before the work, an output that would replace a directory they did not write, an
// input, or the working directory; exit 1 when standard output could not be written.
#include "cacc/io/log_file.hpp"
#include "cli_common.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <vector>

#include <filesystem>
#include <fstream>
#include <string>

using namespace cacc::test;
namespace fs = std::filesystem;

namespace {
bool has(const std::string& s, const std::string& part) { return s.find(part) != s.npos; }
const std::string shipped = std::string(CACC_SOURCE_DIR) + "/models/default.h5";
} // namespace

BOOST_AUTO_TEST_SUITE(safe_outputs)

BOOST_AUTO_TEST_CASE(outputs_refused_before_the_work_and_nothing_lost) {
  TempDir d;
  const fs::path mine = fs::path(d / "mine");
  fs::create_directories(mine);
  std::ofstream(mine / "notes.txt") << "keep me";
  // cacc-export --out DIR deleted DIR.
  auto r = run("cacc-export --model " + shipped + " --out " + mine.string());
  BOOST_TEST(r.status == 1, r.output);
  BOOST_TEST(has(r.output, "cacc-export: error: " + mine.string() + ": is a directory"), r.output);
  BOOST_TEST(lines(r.output) == 1u, r.output);
  BOOST_TEST(read_text(mine / "notes.txt") == "keep me");
  // cacc-calibrate --logs v.h5 --out v.h5 overwrote its input.
  std::ofstream(d / "v.h5") << "a log";
  r = run("cacc-calibrate --model " + shipped + " --logs " + (d / "v.h5") + " --out " +
          (d / "v.h5"));
  BOOST_TEST(r.status == 1, r.output);
  BOOST_TEST(has(r.output, "is an input of this run"), r.output);
  BOOST_TEST(read_text(d / "v.h5") == "a log");
  // cacc-dataset --force: never a directory it did not write, never the working directory.
  std::ofstream(d / "log.h5") << "not read: refused first";
  for (const std::string& out : {mine.string(), std::string(".")}) {
    r = run("sh -c 'cd " + mine.string() + " && " + CACC_BIN_DIR + "/cacc-dataset --logs " +
            (d / "log.h5") + " --force --out " + out + "'");
    BOOST_TEST(r.status == 1, r.output);
    BOOST_TEST(lines(r.output) == 1u, r.output);
    BOOST_TEST((has(r.output, "a directory cacc did not write") ||
                has(r.output, "is the working directory")),
               r.output);
  }
  BOOST_TEST(read_text(mine / "notes.txt") == "keep me");
}

// `cacc-replay --json > r.json` on a full disk left an empty file and exit 0.
BOOST_AUTO_TEST_CASE(a_lost_standard_output_fails_the_run) {
  for (const char* name : {"cacc-replay", "cacc-export", "cacc-dataset"}) {
    const std::string p = name;
    const auto r = run("sh -c '" + std::string(CACC_BIN_DIR) + "/" + p + " --help > /dev/full'");
    BOOST_TEST(r.status == 1, p << ": " << r.output);
    BOOST_TEST(
        has(r.output, p + ": error: standard output: cannot write (No space left on device)"),
        r.output);
  }
}

BOOST_AUTO_TEST_SUITE_END()

BOOST_AUTO_TEST_SUITE(loop_inputs)

// A whole-arm model reads a log's joints by id, never by position: the same log with its
// columns (and their ids) stored in reverse order gave recall 0 where the original gave 1. A log
// without one of the model's joints is refused, naming both.
BOOST_AUTO_TEST_CASE(a_whole_arm_model_reads_the_log_s_joints_by_id) {
  TempDir d;
  auto r = run("cacc-simulate --seed 41 --out " + (d / "a.h5")); // one task, one collision
  BOOST_TEST_REQUIRE(r.status == 0, r.output);
  const cacc::io::TorqueLog a = cacc::io::read_log(d / "a.h5");
  std::int64_t onset = 0;
  for (const auto& e : a.events)
    if (e.cls == 2) onset = e.start_ms;
  BOOST_TEST_REQUIRE(onset > 1000);
  // Around the collision only (the loop is slow in the sanitizer build).
  const std::string slice = " --start " + std::to_string(onset - (sanitized ? 400 : 1000)) +
                            " --end " + std::to_string(onset + (sanitized ? 300 : 1000));
  BOOST_TEST_REQUIRE(a.joint_ids == (std::vector<int>{1, 2, 3, 4, 5, 6, 7}));
  cacc::io::TorqueLog b = a, six = a; // b: columns reversed, each keeping its id
  const std::size_t n = a.samples(), J = 7;
  std::reverse(b.joint_ids.begin(), b.joint_ids.end());
  std::reverse(b.joint_names.begin(), b.joint_names.end());
  for (auto* v : {&b.tau, &b.q, &b.qd})
    for (std::size_t i = 0; i < n && !v->empty(); ++i)
      std::reverse(v->begin() + std::ptrdiff_t(i * J), v->begin() + std::ptrdiff_t((i + 1) * J));
  for (std::size_t i = 0; i < n && !b.joint_label.empty(); ++i)
    std::reverse(b.joint_label.begin() + std::ptrdiff_t(i * J),
                 b.joint_label.begin() + std::ptrdiff_t((i + 1) * J));
  cacc::io::write_log(d / "b.h5", b);
  const auto replay = [&](const std::string& log) {
    const auto x = run("cacc-replay --model " + shipped + " --log " + log + slice);
    BOOST_TEST_REQUIRE(x.status == 0, x.output);
    std::string kept; // the detection and accuracy lines, not the timings
    std::istringstream is(x.output);
    for (std::string l; std::getline(is, l);)
      if (l.rfind("collision", 0) == 0 || l.rfind("false_alarms", 0) == 0 ||
          l.rfind("detection_delay", 0) == 0 || l.rfind("window_accuracy", 0) == 0)
        kept += l + "\n";
    return kept;
  };
  const std::string ra = replay(d / "a.h5");
  BOOST_TEST(ra.find("collisions=1 found=1") != std::string::npos, ra);
  BOOST_TEST(replay(d / "b.h5") == ra);
  // Without joint 7 (its column and id dropped): refused, naming both joint sets.
  six.tau.clear(), six.q.clear(), six.qd.clear(), six.joint_label.clear();
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t j = 0; j < 6; ++j) six.tau.push_back(a.tau[i * J + j]);
  six.joint_ids.pop_back(), six.joint_names.pop_back();
  cacc::io::write_log(d / "six.h5", six);
  r = run("cacc-replay --model " + shipped + " --log " + (d / "six.h5"));
  BOOST_TEST(r.status == 1, r.output);
  BOOST_TEST(has(r.output, "six.h5: 6 joints (1 2 3 4 5 6); the model's loop "
                           "(ProfileArmDetrendNet) takes 7 (1 2 3 4 5 6 7)"),
             r.output);
}

// NaN in a log is refused, or with --hold-nan held by the loop itself and reported as sensor
// faults: replaced at read time it never reached the loop, and a 98 % NaN log gave recall 0 with
// exit 0 and no word.
BOOST_AUTO_TEST_CASE(a_sensor_fault_is_reported_not_hidden) {
  TempDir d;
  auto r = run("cacc-simulate --seed 42 --out " + (d / "a.h5"));
  BOOST_TEST_REQUIRE(r.status == 0, r.output);
  cacc::io::TorqueLog log = cacc::io::read_log(d / "a.h5");
  BOOST_TEST_REQUIRE(log.samples() > 2000u);
  // Samples 700 to 1499 replayed (the loop is slow in the sanitizer build).
  const std::string slice = " --start " + std::to_string(log.time_ms[700]) + " --end " +
                            std::to_string(log.time_ms[1500]);
  for (std::size_t i = 1000; i < 1200; ++i) log.tau[i * 7 + 2] = std::nan(""); // joint 3
  cacc::io::write_log(d / "nan.h5", log);
  r = run("cacc-replay --model " + shipped + " --log " + (d / "nan.h5"));
  BOOST_TEST(r.status == 1, r.output);
  BOOST_TEST(has(r.output, "has a non-finite value at sample 1000, joint 3"), r.output);
  r = run("cacc-replay --hold-nan --model " + shipped + " --log " + (d / "nan.h5") + slice +
          " --trace " + (d / "t.csv"));
  BOOST_TEST_REQUIRE(r.status == 0, r.output);
  // Faulty from the first NaN until the last one has left the 100-sample window.
  BOOST_TEST(has(r.output, "sensor_fault_ticks=299 first_ms=" + std::to_string(log.time_ms[1000])),
             r.output);
  BOOST_TEST(has(r.output, "cacc-replay: warning: "), r.output);
  BOOST_TEST(has(r.output, "reported as a sensor fault (state 255), not as a class"), r.output);
  // Those ticks' state is the fault (255), every other one a class.
  std::ifstream trace(d / "t.csv");
  std::string line;
  std::getline(trace, line);
  std::size_t faulty = 0, ticks = 0, first = 0;
  while (std::getline(trace, line)) {
    const auto a = line.find(';'), b = line.find(';', a + 1), c = line.find(';', b + 1);
    const int state = std::stoi(line.substr(b + 1, c - b - 1));
    if (state == 255 && faulty++ == 0) first = ticks;
    BOOST_TEST((state == 255 || state <= 2), line);
    ++ticks;
  }
  BOOST_TEST(ticks == 800u);
  BOOST_TEST(faulty == 299u);
  BOOST_TEST(first == 300u); // sample 1000 of the slice from 700
  r = run("cacc-replay --hold-nan --model " + shipped + " --log " + (d / "a.h5") + slice);
  BOOST_TEST(has(r.output, "sensor_fault_ticks=0 first_ms=-1"), r.output);
  BOOST_TEST(!has(r.output, "warning"), r.output);
  // A stuck sensor: joint 5 reads 0.0 from sample 1000 on; with --stuck-ms 100 it is a fault
  // from its 100th equal value (sample 1099) to the end of the slice (1499), 401 ticks.
  log = cacc::io::read_log(d / "a.h5");
  for (std::size_t i = 1000; i < log.samples(); ++i) log.tau[i * 7 + 4] = 0.0;
  cacc::io::write_log(d / "stuck.h5", log);
  r = run("cacc-replay --stuck-ms 100 --model " + shipped + " --log " + (d / "stuck.h5") + slice);
  BOOST_TEST(has(r.output, "sensor_fault_ticks=401 first_ms=" + std::to_string(log.time_ms[1099])),
             r.output);
  r = run("cacc-replay --model " + shipped + " --log " + (d / "stuck.h5") + slice); // 30 s: not yet
  BOOST_TEST(has(r.output, "sensor_fault_ticks=0 first_ms=-1"), r.output);
}

BOOST_AUTO_TEST_SUITE_END()
