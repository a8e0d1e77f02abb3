// TensorBoard event files: CRC32C on the standard vector, the golden event bytes, and a
// written file read back by an independent reader (bitwise CRC, its own protobuf decoding).
#define BOOST_TEST_MODULE tensorboard
#include "cacc/io/tensorboard.hpp"
#include "common/files.hpp"
#include "tb_reader.hpp"

#include <boost/test/unit_test.hpp>

#include <filesystem>
#include <fstream>
#include <map>
#include <vector>

using namespace cacc;
using namespace cacc::test;
namespace fs = std::filesystem;

namespace {

std::string hex(const std::string& s) {
  static const char* d = "0123456789abcdef";
  std::string o;
  for (unsigned char c : s) o += d[c >> 4], o += d[c & 15];
  return o;
}

} // namespace

BOOST_AUTO_TEST_SUITE(event_files)

BOOST_AUTO_TEST_CASE(crc32c_standard_vector) {
  BOOST_TEST(io::tb::crc32c("123456789", 9) == 0xe3069283u);
  BOOST_TEST(crc32c_bitwise(reinterpret_cast<const unsigned char*>("123456789"), 9) == 0xe3069283u);
}

// The golden vector: scalar `loss` = 0.5 at step 7, wall_time 1700000001.
BOOST_AUTO_TEST_CASE(golden_scalar_event) {
  const std::string e = io::tb::scalar_event("loss", 0.5f, 7, 1700000001.0);
  BOOST_TEST(hex(e) == "0900004040fc54d94110072a0d0a0b0a046c6f7373150000003f");
  const std::string r = hex(io::tb::record(e));
  BOOST_TEST(r.substr(0, 24) == "1a00000000000000129bd82d");
  BOOST_TEST(r.substr(r.size() - 8) == "368fc084");
  BOOST_TEST(r.size() == (16u + e.size()) * 2);
}

BOOST_AUTO_TEST_CASE(written_file_reads_back) {
  const test::TempDir tmp;
  const fs::path& dir = tmp.path;
  const double before = io::tb::now();
  std::string path;
  {
    io::EventWriter w((dir / "train").string());
    path = w.path();
    BOOST_TEST(fs::path(path).filename().string().rfind("events.out.tfevents.", 0) == 0u);
    w.scalar("epoch_loss", 0.75, 1);
    w.scalar("epoch_accuracy", 0.5, 1);
    w.scalar("epoch_loss", 0.25, 2);
    w.scalar("neg", -3.5, -4);
    // flushed: readable while the writer still holds the file (a run killed now)
    BOOST_TEST(read_events(path).size() == 5u);
  }
  const auto ev = read_events(path);
  BOOST_TEST_REQUIRE(ev.size() == 5u);
  BOOST_TEST(ev[0].file_version == "brain.Event:2");
  BOOST_TEST(ev[0].wall_time >= before - 1);
  const std::vector<std::tuple<std::string, float, std::int64_t>> want = {
      {"epoch_loss", 0.75f, 1},
      {"epoch_accuracy", 0.5f, 1},
      {"epoch_loss", 0.25f, 2},
      {"neg", -3.5f, -4}};
  for (std::size_t k = 0; k < want.size(); ++k) {
    BOOST_TEST(ev[k + 1].tag == std::get<0>(want[k]));
    BOOST_TEST(ev[k + 1].value == std::get<1>(want[k]));
    BOOST_TEST(ev[k + 1].step == std::get<2>(want[k]));
    BOOST_TEST(ev[k + 1].wall_time >= ev[0].wall_time);
  }
  BOOST_CHECK_THROW(io::EventWriter("/proc/no/such/dir"), Error);
}

BOOST_AUTO_TEST_SUITE_END()

// The HParams tab's summaries, decoded by the test's own protobuf reader with the field numbers of
// tensorboard/plugins/hparams/plugin_data.proto and api.proto and google/protobuf/struct.proto.
BOOST_AUTO_TEST_SUITE(hparams)

namespace {
using Fields = std::multimap<int, std::string>;
std::string one(const Fields& f, int field) {
  BOOST_TEST_REQUIRE(f.count(field) == 1u, "field " << field);
  return f.find(field)->second;
}
std::vector<std::string> all(const Fields& f, int field) {
  std::vector<std::string> out;
  for (auto [a, b] = f.equal_range(field); a != b; ++a) out.push_back(a->second);
  return out;
}
double number(const std::string& s) {
  return le<double>(reinterpret_cast<const unsigned char*>(s.data()));
}
std::uint64_t integer(const std::string& s) {
  std::size_t i = 0;
  return varint(s, i);
}
} // namespace

BOOST_AUTO_TEST_CASE(experiment_and_sessions_follow_the_plugins_protos) {
  TempDir dir;
  io::write_hparams_experiment(
      dir.path.string(), {{"filters", {32.0, 64.0}}, {"optimiser", {std::string("adam")}}},
      {{"validation", "epoch_accuracy", true}, {"hparams", "objective/x", false}});
  const auto top = plugin_summaries(event_file(dir.path));
  BOOST_TEST_REQUIRE(top.size() == 1u);
  const auto& [plugin, content] = top.at("_hparams_/experiment");
  BOOST_TEST(plugin == "hparams");
  const Fields data = fields(content);
  BOOST_TEST(data.count(1) == 0u); // version 0
  const Fields x = fields(one(data, 2));
  BOOST_TEST(number(one(x, 3)) > 1.7e9); // time_created_secs
  const auto infos = all(x, 4);
  BOOST_TEST_REQUIRE(infos.size() == 2u);
  const Fields filters = fields(infos[0]), optimiser = fields(infos[1]);
  BOOST_TEST(one(filters, 1) == "filters");
  BOOST_TEST(integer(one(filters, 4)) == 3u); // DATA_TYPE_FLOAT64
  const auto domain = all(fields(one(filters, 5)), 1);
  BOOST_TEST_REQUIRE(domain.size() == 2u);
  BOOST_TEST(number(one(fields(domain[1]), 2)) == 64.0); // number_value
  BOOST_TEST(one(optimiser, 1) == "optimiser");
  BOOST_TEST(integer(one(optimiser, 4)) == 1u);                            // DATA_TYPE_STRING
  BOOST_TEST(one(fields(one(fields(one(optimiser, 5)), 1)), 3) == "adam"); // string_value
  const auto metrics = all(x, 5);
  BOOST_TEST_REQUIRE(metrics.size() == 2u);
  const Fields m0 = fields(metrics[0]), name0 = fields(one(m0, 1));
  BOOST_TEST(one(name0, 1) == "validation");
  BOOST_TEST(one(name0, 2) == "epoch_accuracy");
  BOOST_TEST(integer(one(m0, 5)) == 2u); // DATASET_VALIDATION
  BOOST_TEST(integer(one(fields(metrics[1]), 5)) == 1u);

  const fs::path run = dir.path / "trials" / "3";
  io::write_hparams_session(
      run.string(), {{"filters", 64.0}, {"optimiser", std::string("sgd")}, {"augment", true}},
      100.5, 200.25, false);
  const auto s = plugin_summaries(event_file(run));
  BOOST_TEST_REQUIRE(s.size() == 2u);
  const Fields start = fields(one(fields(s.at("_hparams_/session_start_info").second), 3));
  std::map<std::string, Fields> hp;
  for (const auto& entry : all(start, 1)) {
    const Fields e = fields(entry);
    hp[one(e, 1)] = fields(one(e, 2));
  }
  BOOST_TEST_REQUIRE(hp.size() == 3u);
  BOOST_TEST(number(one(hp.at("filters"), 2)) == 64.0);
  BOOST_TEST(one(hp.at("optimiser"), 3) == "sgd");
  BOOST_TEST(integer(one(hp.at("augment"), 4)) == 1u); // bool_value
  BOOST_TEST(number(one(start, 5)) == 100.5);          // start_time_secs
  const Fields end = fields(one(fields(s.at("_hparams_/session_end_info").second), 4));
  BOOST_TEST(integer(one(end, 1)) == 2u); // STATUS_FAILURE
  BOOST_TEST(number(one(end, 2)) == 200.25);
}

BOOST_AUTO_TEST_SUITE_END()
