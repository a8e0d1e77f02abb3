// TensorBoard event files: CRC32C on the standard vector, the golden event bytes, and a
// written file read back by an independent reader (bitwise CRC, its own protobuf decoding).
#define BOOST_TEST_MODULE tensorboard
#include "cacc/io/tensorboard.hpp"

#include <boost/test/unit_test.hpp>

#include <filesystem>
#include <fstream>
#include <map>
#include <vector>

using namespace cacc;
namespace fs = std::filesystem;

namespace {

std::string hex(const std::string& s) {
  static const char* d = "0123456789abcdef";
  std::string o;
  for (unsigned char c : s) o += d[c >> 4], o += d[c & 15];
  return o;
}

// --- an independent reader ---------------------------------------------------------------------
std::uint32_t crc32c_bitwise(const unsigned char* p, std::size_t n) {
  std::uint32_t c = 0xffffffffu;
  for (std::size_t i = 0; i < n; ++i) {
    c ^= p[i];
    for (int k = 0; k < 8; ++k) c = c & 1 ? (c >> 1) ^ 0x82F63B78u : c >> 1;
  }
  return c ^ 0xffffffffu;
}
std::uint32_t unmask(std::uint32_t m) {
  const std::uint32_t r = m - 0xa282ead8u;
  return (r >> 17) | (r << 15);
}
template <class T>
T le(const unsigned char* p) {
  T v{};
  for (std::size_t i = 0; i < sizeof(T); ++i) reinterpret_cast<unsigned char*>(&v)[i] = p[i];
  return v;
}
std::uint64_t varint(const std::string& s, std::size_t& i) {
  std::uint64_t v = 0;
  for (int shift = 0;; shift += 7) {
    const auto b = static_cast<unsigned char>(s.at(i++));
    v |= std::uint64_t(b & 0x7f) << shift;
    if (!(b & 0x80)) return v;
  }
}
struct Event {
  double wall_time = 0;
  std::int64_t step = 0;
  std::string file_version, tag;
  float value = 0;
};
// field -> (wire type, payload) of one message
std::multimap<int, std::string> fields(const std::string& m) {
  std::multimap<int, std::string> out;
  for (std::size_t i = 0; i < m.size();) {
    const std::uint64_t key = varint(m, i);
    const int field = int(key >> 3), wire = int(key & 7);
    if (wire == 0) {
      const std::size_t a = i;
      varint(m, i);
      out.insert({field, m.substr(a, i - a)});
    } else if (wire == 1) {
      out.insert({field, m.substr(i, 8)}), i += 8;
    } else if (wire == 5) {
      out.insert({field, m.substr(i, 4)}), i += 4;
    } else if (wire == 2) {
      const std::size_t n = varint(m, i);
      out.insert({field, m.substr(i, n)}), i += n;
    } else {
      BOOST_FAIL("unexpected wire type " << wire);
    }
  }
  return out;
}
std::vector<Event> read_events(const std::string& path) {
  std::ifstream is(path, std::ios::binary);
  const std::string b((std::istreambuf_iterator<char>(is)), {});
  const auto* u = reinterpret_cast<const unsigned char*>(b.data());
  std::vector<Event> out;
  for (std::size_t i = 0; i < b.size();) {
    BOOST_TEST_REQUIRE(i + 12 <= b.size());
    const auto n = le<std::uint64_t>(u + i);
    BOOST_TEST_REQUIRE(unmask(le<std::uint32_t>(u + i + 8)) == crc32c_bitwise(u + i, 8));
    BOOST_TEST_REQUIRE(i + 16 + n <= b.size());
    const std::string data = b.substr(i + 12, n);
    BOOST_TEST_REQUIRE(unmask(le<std::uint32_t>(u + i + 12 + n)) == crc32c_bitwise(u + i + 12, n));
    Event e;
    for (const auto& [f, v] : fields(data)) {
      const auto* q = reinterpret_cast<const unsigned char*>(v.data());
      if (f == 1) e.wall_time = le<double>(q);
      if (f == 2) {
        std::size_t k = 0;
        e.step = std::int64_t(varint(v, k));
      }
      if (f == 3) e.file_version = v;
      if (f == 5)
        for (const auto& [vf, value] : fields(v)) {
          BOOST_TEST_REQUIRE(vf == 1);
          for (const auto& [tf, t] : fields(value)) {
            if (tf == 1) e.tag = t;
            if (tf == 2) e.value = le<float>(reinterpret_cast<const unsigned char*>(t.data()));
          }
        }
    }
    out.push_back(e);
    i += 16 + n;
  }
  return out;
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
  const fs::path dir = fs::temp_directory_path() / ("cacc-tb-" + std::to_string(::getpid()));
  fs::remove_all(dir);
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
  fs::remove_all(dir);
  BOOST_CHECK_THROW(io::EventWriter("/proc/no/such/dir"), Error);
}

BOOST_AUTO_TEST_SUITE_END()
