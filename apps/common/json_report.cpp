// JsonReport over nlohmann-json (json_report.hpp).
#include "json_report.hpp"

#include <nlohmann/json.hpp>

#include <charconv>
#include <cmath>
#include <cstdlib>

namespace cacc::apps {

struct JsonReport::Impl {
  nlohmann::json j = nlohmann::json::object();
  nlohmann::json& at(const std::string& pointer) {
    return j[nlohmann::json::json_pointer(pointer)];
  }
};

JsonReport::JsonReport() : impl_(std::make_unique<Impl>()) {}
JsonReport::~JsonReport() = default;

void JsonReport::put(const std::string& p, double v) {
  if (std::isfinite(v))
    impl_->at(p) = v;
  else
    impl_->at(p) = nullptr;
}
void JsonReport::put(const std::string& p, float v) {
  if (!std::isfinite(v)) return put_null(p);
  char b[32];
  const auto r = std::to_chars(b, b + sizeof b, v);
  impl_->at(p) = std::strtod(std::string(b, r.ptr).c_str(), nullptr);
}
void JsonReport::put(const std::string& p, const std::string& v) { impl_->at(p) = v; }
void JsonReport::put(const std::string& p, bool v) { impl_->at(p) = v; }
void JsonReport::put_null(const std::string& p) { impl_->at(p) = nullptr; }
void JsonReport::put_integer(const std::string& p, std::int64_t v) { impl_->at(p) = v; }
void JsonReport::put(const std::string& p, const std::vector<std::string>& v) { impl_->at(p) = v; }
void JsonReport::put(const std::string& p, const std::vector<double>& v) {
  auto& a = impl_->at(p) = nlohmann::json::array();
  for (double x : v) a.push_back(std::isfinite(x) ? nlohmann::json(x) : nlohmann::json(nullptr));
}

std::string JsonReport::dump() const { return impl_->j.dump(2) + "\n"; }

void put_detection(JsonReport& j, const std::string& p, const eval::Detection& d) {
  j.put(p + "/collision_recall", d.recall());
  j.put(p + "/detection_delay_ms/median", d.delay_median());
  j.put(p + "/detection_delay_ms/p95", d.delay_p95());
  j.put(p + "/false_alarms_per_min", d.false_alarms_per_min());
  j.put(p + "/collisions", d.collisions);
  j.put(p + "/found", d.found());
  j.put(p + "/false_alarms", d.alarms);
  j.put(p + "/minutes", d.minutes);
}

void put_operating_point(JsonReport& j, const std::string& p, const rt::OperatingPoint& o) {
  j.put(p + "/collision_probability", o.collision_probability);
  j.put(p + "/confirm_contact", o.confirm_contact);
  j.put(p + "/confirm_collision", o.confirm_collision);
  j.put(p + "/hold_ms", o.hold_ms);
}

void put_latency(JsonReport& j, const std::string& p, const std::vector<float>& us) {
  const auto q = [&](double f) { return us.empty() ? NAN : float(eval::quantile(us, f)); };
  j.put(p + "/p50", q(0.5));
  j.put(p + "/p99", q(0.99));
  j.put(p + "/p99.9", q(0.999));
  j.put(p + "/max", q(1.0));
}

} // namespace cacc::apps
