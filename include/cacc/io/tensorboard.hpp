#pragma once
/// \file
/// TensorBoard event files without TensorFlow (docs/logging.md): TFRecord framing (little-endian
/// uint64 length, masked CRC32C of the length, the serialized `Event`, masked CRC32C of the data),
/// a first event with `file_version = "brain.Event:2"`, then scalar events. The few protobuf fields
/// are encoded by hand:
///   Event   { double wall_time = 1; int64 step = 2; string file_version = 3; Summary summary = 5;
///   } Summary { repeated Value value = 1; }   Value { string tag = 1; float simple_value = 2; }
/// Every event is flushed, so a run killed mid-way leaves a readable file.
///
/// TensorBoard's HParams tab reads plugin summaries (a Value with `SummaryMetadata metadata = 9`,
/// whose `PluginData plugin_data = 1` holds `plugin_name = 1` "hparams" and `content = 2`, a
/// serialized `HParamsPluginData`; tensorboard/plugins/hparams/{plugin_data,api}.proto):
///   HParamsPluginData { Experiment experiment = 2; SessionStartInfo session_start_info = 3;
///                       SessionEndInfo session_end_info = 4; }   (version 1 left 0)
///   Experiment { double time_created_secs = 3; repeated HParamInfo hparam_infos = 4;
///                repeated MetricInfo metric_infos = 5; }
///   HParamInfo { string name = 1; DataType type = 4; ListValue domain_discrete = 5; }
///   MetricInfo { MetricName name = 1 { string group = 1; string tag = 2; };
///                DatasetType dataset_type = 5; }
///   SessionStartInfo { map<string, Value> hparams = 1; double start_time_secs = 5; }
///   SessionEndInfo { Status status = 1; double end_time_secs = 2; }
///   google.protobuf.Value { double number_value = 2; string string_value = 3;
///                           bool bool_value = 4; }   ListValue { repeated Value values = 1; }
/// The experiment goes into the top of the log directory, each session into its own run; a
/// metric (group, tag) of a session is the scalar `tag` of the run SESSION/group.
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
#include <utility>
#include <variant>
#include <vector>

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

inline void put_double(std::string& s, int field, double v) {
  put_varint(s, std::uint64_t(field) << 3 | 1);
  put_le(s, v);
}
inline void put_uint(std::string& s, int field, std::uint64_t v) {
  put_varint(s, std::uint64_t(field) << 3 | 0);
  put_varint(s, v);
}

/// The serialized Event of a plugin summary (no tensor: TensorBoard supplies its null tensor).
inline std::string plugin_event(const std::string& tag, const std::string& plugin,
                                const std::string& content, double wall_time) {
  std::string data; // PluginData
  put_bytes(data, 1, plugin);
  put_bytes(data, 2, content);
  std::string meta; // SummaryMetadata
  put_bytes(meta, 1, data);
  std::string v; // Value
  put_bytes(v, 1, tag);
  put_bytes(v, 9, meta);
  std::string summary;
  put_bytes(summary, 1, v);
  std::string e;
  put_double(e, 1, wall_time);
  put_uint(e, 2, 0);
  put_bytes(e, 5, summary);
  return e;
}

/// A hyper-parameter's value as TensorBoard shows it: a number, a string or a flag.
using HValue = std::variant<double, std::string, bool>;

/// google.protobuf.Value of v.
inline std::string proto_value(const HValue& v) {
  std::string s;
  if (const auto* d = std::get_if<double>(&v))
    put_double(s, 2, *d);
  else if (const auto* t = std::get_if<std::string>(&v))
    put_bytes(s, 3, *t);
  else
    put_uint(s, 4, std::get<bool>(v) ? 1 : 0);
  return s;
}

struct HParamInfo {
  std::string name;
  std::vector<HValue> values; ///< its domain; the type is the values' (all of one type)
};
struct MetricInfo {
  std::string group, tag; ///< the scalar `tag` of the run SESSION/group
  bool validation = true; ///< DATASET_VALIDATION, else DATASET_TRAINING
};

/// HParamsPluginData of an experiment.
inline std::string hparams_experiment(const std::vector<HParamInfo>& hparams,
                                      const std::vector<MetricInfo>& metrics, double created) {
  std::string x;
  put_double(x, 3, created);
  for (const auto& h : hparams) {
    std::string info, list;
    put_bytes(info, 1, h.name);
    const std::size_t kind = h.values.empty() ? 0 : h.values.front().index();
    put_uint(info, 4, kind == 0 ? 3 : kind == 1 ? 1 : 2); // DATA_TYPE_FLOAT64, _STRING, _BOOL
    for (const auto& v : h.values) put_bytes(list, 1, proto_value(v));
    put_bytes(info, 5, list);
    put_bytes(x, 4, info);
  }
  for (const auto& m : metrics) {
    std::string name, info;
    put_bytes(name, 1, m.group);
    put_bytes(name, 2, m.tag);
    put_bytes(info, 1, name);
    put_uint(info, 5, m.validation ? 2 : 1);
    put_bytes(x, 5, info);
  }
  std::string data;
  put_bytes(data, 2, x);
  return data;
}

/// HParamsPluginData of a session's start: its hyper-parameters.
inline std::string hparams_session_start(const std::vector<std::pair<std::string, HValue>>& hp,
                                         double start) {
  std::string x;
  for (const auto& [k, v] : hp) {
    std::string entry;
    put_bytes(entry, 1, k);
    put_bytes(entry, 2, proto_value(v));
    put_bytes(x, 1, entry);
  }
  put_double(x, 5, start);
  std::string data;
  put_bytes(data, 3, x);
  return data;
}

/// HParamsPluginData of a session's end: STATUS_SUCCESS or STATUS_FAILURE.
inline std::string hparams_session_end(bool success, double end) {
  std::string x;
  put_uint(x, 1, success ? 1 : 2);
  put_double(x, 2, end);
  std::string data;
  put_bytes(data, 4, x);
  return data;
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
  /// A plugin summary (step 0): `content` is the plugin's serialized data.
  void plugin(const std::string& tag, const std::string& plugin_name, const std::string& content) {
    write(tb::plugin_event(tag, plugin_name, content, tb::now()));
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

/// The HParams tab's experiment, in the top run of a log directory `dir`.
inline void write_hparams_experiment(const std::string& dir,
                                     const std::vector<tb::HParamInfo>& hparams,
                                     const std::vector<tb::MetricInfo>& metrics) {
  EventWriter w(dir);
  w.plugin("_hparams_/experiment", "hparams", tb::hparams_experiment(hparams, metrics, tb::now()));
}

/// One session of the HParams tab (a trial) in its run `dir`: its hyper-parameters, when it
/// started and ended, and whether it succeeded.
inline void write_hparams_session(const std::string& dir,
                                  const std::vector<std::pair<std::string, tb::HValue>>& hparams,
                                  double start, double end, bool success) {
  EventWriter w(dir);
  w.plugin("_hparams_/session_start_info", "hparams", tb::hparams_session_start(hparams, start));
  w.plugin("_hparams_/session_end_info", "hparams", tb::hparams_session_end(success, end));
}

} // namespace cacc::io
