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
