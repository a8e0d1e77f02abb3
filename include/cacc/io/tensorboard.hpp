#pragma once
/// \file
/// TensorBoard event files without TensorFlow (docs/logging.md): TFRecord framing (little-endian
/// uint64 length, masked CRC32C of the length, the serialized `Event`, masked CRC32C of the data),
/// a first event with `file_version = "brain.Event:2"`, then scalar events. The few protobuf fields
/// are encoded by hand:
///   Event   { double wall_time = 1; int64 step = 2; string file_version = 3; Summary summary = 5;
///   } Summary { repeated Value value = 1; }   Value { string tag = 1; float simple_value = 2; }
/// Every event is flushed, so a run killed mid-way leaves a readable file.
#include "cacc/core/error.hpp"

#include <unistd.h>

#include <algorithm>
#include <array>
#include <bit>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <string>

namespace cacc::io {

namespace tb {

/// CRC-32C (Castagnoli, reflected polynomial 0x82F63B78), table-driven.
inline std::uint32_t crc32c(const void* data, std::size_t n, std::uint32_t crc = 0) {
  static const auto table = [] {
    std::array<std::uint32_t, 256> t{};
    for (std::uint32_t i = 0; i < 256; ++i) {
      std::uint32_t c = i;
      for (int k = 0; k < 8; ++k) c = (c >> 1) ^ ((c & 1u) ? 0x82F63B78u : 0u);
      t[i] = c;
    }
    return t;
  }();
  const auto* p = static_cast<const unsigned char*>(data);
  crc = ~crc;
  for (std::size_t i = 0; i < n; ++i) crc = table[(crc ^ p[i]) & 0xffu] ^ (crc >> 8);
  return ~crc;
}

/// TFRecord's mask: ((crc >> 15) | (crc << 17)) + 0xa282ead8.
inline std::uint32_t masked_crc(const void* data, std::size_t n) {
  const std::uint32_t c = crc32c(data, n);
  return ((c >> 15) | (c << 17)) + 0xa282ead8u;
}

inline void put_varint(std::string& s, std::uint64_t v) {
  while (v >= 0x80) s += char((v & 0x7f) | 0x80), v >>= 7;
  s += char(v);
}
template <class T>
void put_le(std::string& s, T v) { // fixed-width little-endian (doubles and floats by their bits)
  unsigned char b[sizeof(T)];
  std::memcpy(b, &v, sizeof(T));
  if constexpr (std::endian::native == std::endian::big) std::reverse(b, b + sizeof(T));
  s.append(reinterpret_cast<const char*>(b), sizeof(T));
}
inline void put_bytes(std::string& s, int field, const std::string& bytes) {
  put_varint(s, std::uint64_t(field) << 3 | 2);
  put_varint(s, bytes.size());
  s += bytes;
}

/// The serialized Event of one scalar.
inline std::string scalar_event(const std::string& tag, float value, std::int64_t step,
                                double wall_time) {
  std::string v; // Value
  put_bytes(v, 1, tag);
  put_varint(v, 2u << 3 | 5);
  put_le(v, value);
  std::string summary;
  put_bytes(summary, 1, v);
  std::string e;
  put_varint(e, 1u << 3 | 1);
  put_le(e, wall_time);
  put_varint(e, 2u << 3 | 0);
  put_varint(e, std::uint64_t(step)); // int64: two's complement, as protobuf does
  put_bytes(e, 5, summary);
  return e;
}

inline std::string file_version_event(double wall_time) {
  std::string e;
  put_varint(e, 1u << 3 | 1);
  put_le(e, wall_time);
  put_bytes(e, 3, "brain.Event:2");
  return e;
}

/// One TFRecord: length, masked CRC of the length, data, masked CRC of the data.
inline std::string record(const std::string& data) {
  std::string r;
  put_le(r, std::uint64_t(data.size()));
  const std::uint32_t len_crc = masked_crc(r.data(), 8);
  put_le(r, len_crc);
  r += data;
  put_le(r, masked_crc(data.data(), data.size()));
  return r;
}

inline double now() {
  return std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
}

} // namespace tb

/// One TensorBoard run: `DIR/events.out.tfevents.<unix time>.<host>`.
class EventWriter {
public:
  explicit EventWriter(const std::string& dir) {
    std::error_code ec;
    std::filesystem::create_directories(dir, ec);
    char host[256] = "localhost";
    ::gethostname(host, sizeof host - 1);
    const double t = tb::now();
    path_ = dir + "/events.out.tfevents." + std::to_string(std::int64_t(t)) + "." + host;
    f_ = std::fopen(path_.c_str(), "wb");
    if (!f_) throw Error(path_ + ": cannot create the event file");
    write(tb::file_version_event(t));
  }
  EventWriter(const EventWriter&) = delete;
  EventWriter& operator=(const EventWriter&) = delete;
  ~EventWriter() {
    if (f_) std::fclose(f_);
  }

  void scalar(const std::string& tag, double value, std::int64_t step) {
    write(tb::scalar_event(tag, float(value), step, tb::now()));
  }
  const std::string& path() const noexcept { return path_; }

private:
  void write(const std::string& event) {
    const std::string r = tb::record(event);
    if (std::fwrite(r.data(), 1, r.size(), f_) != r.size() || std::fflush(f_) != 0)
      throw Error(path_ + ": write failed");
  }
  std::string path_;
  std::FILE* f_ = nullptr;
};

} // namespace cacc::io
