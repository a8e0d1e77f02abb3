#pragma once
// A program's results as one JSON object (the --json flag of cacc-predict, cacc-replay and
// cacc-evaluate): built by JSON pointer ("/detection/collision_recall", "/collisions/0/time_ms"),
// so that the programs do not each compile nlohmann-json (json_report.cpp does, once).
#include "cacc/eval/detection.hpp"
#include "cacc/realtime/operating_point.hpp"
#include "cacc/registry/score.hpp"

#include <cstdint>
#include <memory>
#include <string>
#include <type_traits>
#include <vector>

namespace cacc::apps {

class JsonReport {
public:
  JsonReport();
  ~JsonReport();
  JsonReport(const JsonReport&) = delete;
  JsonReport& operator=(const JsonReport&) = delete;

  /// Sets the value at `pointer`, creating the objects (and the next array element) on the way.
  /// A non-finite number is written as null.
  void put(const std::string& pointer, double v);
  /// A float as the shortest decimal that reads back as it (0.995, not 0.9950000047683716).
  void put(const std::string& pointer, float v);
  void put(const std::string& pointer, const std::string& v);
  void put(const std::string& pointer, const char* v) { put(pointer, std::string(v)); }
  void put(const std::string& pointer, bool v);
  void put_null(const std::string& pointer);
  template <class I>
  requires(std::is_integral_v<I> && !std::is_same_v<I, bool>) void put(const std::string& pointer,
                                                                       I v) {
    put_integer(pointer, static_cast<std::int64_t>(v));
  }
  void put(const std::string& pointer, const std::vector<std::string>& v);
  void put(const std::string& pointer, const std::vector<double>& v);

  /// The object, indented by 2, with a final newline.
  std::string dump() const;

private:
  void put_integer(const std::string& pointer, std::int64_t v);
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// `name` as one JSON pointer token ("~" and "/" escaped), for keys that come from data.
inline std::string json_key(const std::string& name) {
  std::string k;
  for (char c : name)
    k += c == '~' ? std::string("~0") : c == '/' ? std::string("~1") : std::string(1, c);
  return k;
}

/// `d` under `pointer`: collision_recall, detection_delay_ms {median, p95},
/// false_alarms_per_min, collisions, found, false_alarms, minutes (the detection lines' values).
void put_detection(JsonReport& j, const std::string& pointer, const eval::Detection& d);

/// `o` under `pointer`: collision_probability, confirm_contact, confirm_collision, hold_ms.
void put_operating_point(JsonReport& j, const std::string& pointer, const rt::OperatingPoint& o);

/// Tick latencies (us) under `pointer`: p50, p99, p99.9, max.
void put_latency(JsonReport& j, const std::string& pointer, const std::vector<float>& us);

/// cacc-replay --logs --json: {model, network, logs: [{log, ticks, sensor_fault_ticks,
/// detection}], detection (pooled)}.
inline std::string pooled_json(const registry::PooledScore& s, const std::string& model,
                               const std::string& net) {
  JsonReport j;
  j.put("/model", model), j.put("/network", net);
  for (std::size_t i = 0; i < s.logs.size(); ++i) {
    const std::string at = "/logs/" + std::to_string(i);
    j.put(at + "/log", s.logs[i].log), j.put(at + "/ticks", s.logs[i].ticks);
    j.put(at + "/sensor_fault_ticks", s.logs[i].fault_ticks);
    put_detection(j, at + "/detection", s.logs[i].detection);
  }
  put_detection(j, "/detection", s.pooled);
  return j.dump();
}

} // namespace cacc::apps
