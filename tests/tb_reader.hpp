#pragma once
// An event-file reader for the tests, independent of cacc/io/tensorboard.hpp: a bitwise CRC32C
// and its own protobuf decoding; every record's CRCs are checked.
#include <boost/test/unit_test.hpp>

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <map>
#include <string>
#include <vector>

namespace cacc::test {

// --- an independent reader ---------------------------------------------------------------------
inline std::uint32_t crc32c_bitwise(const unsigned char* p, std::size_t n) {
  std::uint32_t c = 0xffffffffu;
  for (std::size_t i = 0; i < n; ++i) {
    c ^= p[i];
    for (int k = 0; k < 8; ++k) c = c & 1 ? (c >> 1) ^ 0x82F63B78u : c >> 1;
  }
  return c ^ 0xffffffffu;
}
inline std::uint32_t unmask(std::uint32_t m) {
  const std::uint32_t r = m - 0xa282ead8u;
  return (r >> 17) | (r << 15);
}
template <class T>
T le(const unsigned char* p) {
  T v{};
  for (std::size_t i = 0; i < sizeof(T); ++i) reinterpret_cast<unsigned char*>(&v)[i] = p[i];
  return v;
}
inline std::uint64_t varint(const std::string& s, std::size_t& i) {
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
inline std::multimap<int, std::string> fields(const std::string& m) {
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
/// The serialized events of a file, every record's CRCs checked.
inline std::vector<std::string> read_records(const std::string& path) {
  std::ifstream is(path, std::ios::binary);
  const std::string b((std::istreambuf_iterator<char>(is)), {});
  const auto* u = reinterpret_cast<const unsigned char*>(b.data());
  std::vector<std::string> out;
  for (std::size_t i = 0; i < b.size();) {
    BOOST_TEST_REQUIRE(i + 12 <= b.size());
    const auto n = le<std::uint64_t>(u + i);
    BOOST_TEST_REQUIRE(unmask(le<std::uint32_t>(u + i + 8)) == crc32c_bitwise(u + i, 8));
    BOOST_TEST_REQUIRE(i + 16 + n <= b.size());
    out.push_back(b.substr(i + 12, n));
    BOOST_TEST_REQUIRE(unmask(le<std::uint32_t>(u + i + 12 + n)) == crc32c_bitwise(u + i + 12, n));
    i += 16 + n;
  }
  return out;
}

inline std::vector<Event> read_events(const std::string& path) {
  std::vector<Event> out;
  for (const std::string& data : read_records(path)) {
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
  }
  return out;
}

/// The one event file of a run directory.
inline std::string event_file(const std::filesystem::path& dir) {
  std::vector<std::filesystem::path> files;
  for (const auto& e : std::filesystem::directory_iterator(dir))
    if (e.path().filename().string().rfind("events.out.tfevents.", 0) == 0) files.push_back(e);
  BOOST_TEST_REQUIRE(files.size() == 1u, dir.string()
                                             << " holds " << files.size() << " event files");
  return files.front().string();
}

/// Of every plugin summary in a file: tag -> (plugin name, content).
inline std::map<std::string, std::pair<std::string, std::string>>
plugin_summaries(const std::string& path) {
  std::map<std::string, std::pair<std::string, std::string>> out;
  for (const std::string& data : read_records(path))
    for (const auto& [f, summary] : fields(data)) {
      if (f != 5) continue;
      for (const auto& [vf, value] : fields(summary)) {
        std::string tag, plugin, content;
        for (const auto& [tf, t] : fields(value)) {
          if (tf == 1) tag = t;
          if (tf == 9)
            for (const auto& [mf, m] : fields(t))
              if (mf == 1)
                for (const auto& [pf, p] : fields(m)) {
                  if (pf == 1) plugin = p;
                  if (pf == 2) content = p;
                }
        }
        if (!plugin.empty()) out[tag] = {plugin, content};
      }
    }
  return out;
}

/// The events of the one event file in a run directory.
inline std::vector<Event> read_run(const std::filesystem::path& dir) {
  return read_events(event_file(dir));
}

} // namespace cacc::test
