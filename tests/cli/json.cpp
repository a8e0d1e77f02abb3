// --json: cacc-replay, cacc-predict and cacc-evaluate print one JSON object, nothing else on
// stdout, holding the values their text output holds; a log's predictions.csv says where each
// window is.
#include "cacc/io/log_file.hpp"
#include "cli_common.hpp"

#include <nlohmann/json.hpp>

#include <cmath>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

using namespace cacc;
using namespace cacc::test;
using nlohmann::json;

namespace {

/// The value of `key=` in key=value text (up to the next space or line end).
std::string value_of(const std::string& text, const std::string& key) {
  const auto at = text.find(key + "=");
  BOOST_TEST_REQUIRE(at != std::string::npos, key << " not in\n" << text);
  const auto from = at + key.size() + 1;
  return text.substr(from, text.find_first_of(" \n", from) - from);
}

/// The whole output as one JSON object: it must parse, with nothing before or after.
json parse(const Result& r) {
  BOOST_TEST_REQUIRE(r.status == 0, r.output);
  json j;
  BOOST_REQUIRE_NO_THROW(j = json::parse(r.output));
  BOOST_TEST_REQUIRE(j.is_object());
  return j;
}

} // namespace

BOOST_AUTO_TEST_SUITE(json_outputs)

BOOST_AUTO_TEST_CASE(each_program_prints_the_values_of_its_text_as_one_object) {
  TempDir d;
  BOOST_TEST_REQUIRE(run("cacc-simulate --seed 12 --duration 8 --out " + d / "s.h5").status == 0);
  const io::TorqueLog log = io::read_log(d / "s.h5");
  std::int64_t onset = -1;
  for (const auto& e : log.events)
    if (e.cls == 2 && onset < 0) onset = e.start_ms;
  BOOST_TEST_REQUIRE(onset > 2000);

  // cacc-replay: the same loop twice, key=value lines and JSON.
  const std::string replay = "cacc-replay --log " + d / "s.h5" + " --start " +
                             std::to_string(onset - 1500) + " --end " + std::to_string(onset + 500);
  const auto text = run(replay);
  BOOST_TEST_REQUIRE(text.status == 0, text.output);
  const json rj = parse(run(replay + " --json"));
  BOOST_TEST(rj.at("ticks").get<long>() == 2000);
  BOOST_TEST(rj.at("network").get<std::string>() == value_of(text.output, "network"));
  BOOST_TEST(rj.at("schedule").get<std::string>() == value_of(text.output, "schedule"));
  BOOST_TEST(rj.at("heap_allocations_in_loop").get<long>() == 0);
  BOOST_TEST(rj.at("operating_point_source").get<std::string>() == "model");
  const json& det = rj.at("detection");
  BOOST_TEST(det.at("collisions").get<long>() == std::stol(value_of(text.output, "collisions")));
  BOOST_TEST(det.at("found").get<long>() == std::stol(value_of(text.output, "found")));
  BOOST_TEST(det.at("false_alarms").get<long>() ==
             std::stol(value_of(text.output, "false_alarms")));
  BOOST_TEST(std::abs(det.at("collision_recall").get<double>() -
                      std::stod(value_of(text.output, "collision_recall"))) < 1e-4);
  BOOST_TEST(std::abs(rj.at("window_accuracy").get<double>() -
                      std::stod(value_of(text.output, "window_accuracy"))) < 1e-4);
  BOOST_TEST(std::abs(det.at("minutes").get<double>() - 2000 / 60000.0) < 1e-9);
  for (const char* q : {"p50", "p99", "p99.9", "max"})
    BOOST_TEST(rj.at("tick_latency_us").at(q).get<double>() > 0, q);

  // cacc-predict, a log's windows: the JSON's counts are the CSV's rows, and the CSV says where
  // each window is and what the label there was.
  const std::string model = test::fixture("thesis_net.model.h5");
  const std::string windows = "cacc-predict --model " + model + " --input " + d / "s.h5" +
                              " --joint 2 --start " + std::to_string(onset - 5) + " --end " +
                              std::to_string(onset + 5) + " --output " + d / "w";
  const json pj = parse(run(windows + " --json"));
  BOOST_TEST(pj.at("predictions").get<long>() == 10);
  BOOST_TEST(pj.at("labelled").get<long>() == 10);
  long counted = 0;
  for (const auto& [name, n] : pj.at("counts").items()) counted += n.get<long>();
  BOOST_TEST(counted == 10);
  BOOST_TEST(pj.at("outputs").at("predictions_csv").get<std::string>() == d / "w/predictions.csv");
  std::ifstream csv(d / "w/predictions.csv");
  std::string line;
  std::getline(csv, line);
  BOOST_TEST(line == "path;class_id;label;p0;p1;p2;time_ms;joint;true_class_id");
  std::size_t right = 0, rows = 0;
  for (std::int64_t t = onset - 5; std::getline(csv, line); ++t, ++rows) {
    std::vector<std::string> f;
    std::stringstream ss(line);
    for (std::string x; std::getline(ss, x, ';');) f.push_back(x);
    BOOST_TEST_REQUIRE(f.size() == 9u, line);
    BOOST_TEST(std::stoll(f[6]) == t);
    BOOST_TEST(f[7] == "2");
    const int label = std::min<int>(log.label[log.index_at(t)], 2);
    BOOST_TEST(std::stoi(f[8]) == label, line);
    right += std::stoi(f[1]) == label;
  }
  BOOST_TEST(rows == 10u);
  BOOST_TEST(std::abs(pj.at("accuracy").get<double>() - double(right) / 10.0) < 1e-12);

  // cacc-predict in the loop: its collisions are the JSON's list, as the text says them.
  if (!sanitized) { // the whole log through the loop: 28 s of ticks
    const std::string loop = "cacc-predict --input " + d / "s.h5" + " --output " + d / "l";
    const auto lt = run(loop);
    BOOST_TEST_REQUIRE(lt.status == 0, lt.output);
    const json lj = parse(run(loop + " --json"));
    const json& ld = lj.at("detection");
    BOOST_TEST(ld.at("collisions").get<long>() == std::stol(value_of(lt.output, "collisions")));
    BOOST_TEST(lj.at("collisions").size() == ld.at("collisions").get<std::size_t>());
    BOOST_TEST(lj.value("false_alarms_ms", json::array()).size() ==
               ld.at("false_alarms").get<std::size_t>());
    std::size_t found = 0;
    for (const auto& c : lj.at("collisions")) found += c.at("detected").get<bool>();
    BOOST_TEST(found == ld.at("found").get<std::size_t>());
    const auto first = lt.output.find("collision 1 at ");
    BOOST_TEST_REQUIRE(first != std::string::npos, lt.output);
    BOOST_TEST(lj.at("collisions").at(0).at("time_ms").get<std::int64_t>() ==
               std::stoll(lt.output.substr(first + 15)));
    BOOST_TEST(lj.at("ticks").get<std::size_t>() == log.samples());
  }

  // cacc-evaluate: the report's accuracy; the matrix and the supports add up to the samples.
  BOOST_TEST_REQUIRE(run("cacc-dataset --logs " + d / "s.h5" +
                         " --joints 2 --stride 7 --max-per-class 8 --test-fraction 0 --out " +
                         d / "img")
                         .status == 0);
  const std::string eval = "cacc-evaluate --model " + model + " --dataset " + d / "img" +
                           " --split Train --out " + d / "e";
  const auto et = run(eval);
  BOOST_TEST_REQUIRE(et.status == 0, et.output);
  const json ej = parse(run(eval + " --json"));
  const std::string acc = et.output.substr(et.output.rfind("accuracy: ") + 10);
  BOOST_TEST(std::abs(ej.at("accuracy").get<double>() - std::stod(acc)) < 1e-4);
  const long n = ej.at("samples").get<long>();
  long cells = 0, supports = 0, diagonal = 0;
  for (std::size_t t = 0; t < ej.at("confusion").size(); ++t)
    for (std::size_t p = 0; p < ej.at("confusion").at(t).size(); ++p) {
      cells += ej.at("confusion").at(t).at(p).get<long>();
      if (t == p) diagonal += ej.at("confusion").at(t).at(p).get<long>();
    }
  for (const auto& c : ej.at("per_class")) supports += c.at("support").get<long>();
  BOOST_TEST(cells == n);
  BOOST_TEST(supports == n);
  BOOST_TEST(std::abs(ej.at("accuracy").get<double>() - double(diagonal) / double(n)) < 1e-12);
  BOOST_TEST(ej.at("classes").size() == 3u);
  // cacc-predict on the same images, one by one: the same accuracy.
  const json ij = parse(run("cacc-predict --model " + model + " --input " + d / "img" +
                            " --split Train --output " + d / "i --json"));
  BOOST_TEST(ij.at("predictions").get<long>() == n);
  BOOST_TEST(ij.at("labelled").get<long>() == n);
  BOOST_TEST(std::abs(ij.at("accuracy").get<double>() - ej.at("accuracy").get<double>()) < 1e-12);
  BOOST_TEST(ij.at("latency_ms").at("first").get<double>() > 0);
}

BOOST_AUTO_TEST_SUITE_END()
