#pragma once
/// \file
/// The operating point of the real-time loop - the Collision probability a window needs, the
/// confirmations of Contact and Collision, the hold time - as a model file records it
/// (`operating_point`, docs/model-format.md), so that it travels with the model it was chosen
/// for: `cacc-replay` and a `StreamConfig` made from the model use it unless told otherwise.
#include "cacc/core/error.hpp"
#include "cacc/core/parse.hpp"
#include "cacc/realtime/debounce.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <optional>
#include <span>
#include <sstream>
#include <string>

namespace cacc::rt {

struct OperatingPoint {
  float collision_probability = 0; ///< 0: argmax
  // DebounceConfig's defaults; one tick is one ms (the loop runs at 1 kHz).
  int confirm_contact = DebounceConfig{}.confirm[1],
      confirm_collision = DebounceConfig{}.confirm[2];
  int hold_ms = DebounceConfig{}.hold_ticks;
  bool operator==(const OperatingPoint&) const = default;
};

/// "collision_probability=0.9;confirm_contact=3;confirm_collision=5;hold_ms=100".
inline std::string to_string(const OperatingPoint& p) {
  std::ostringstream os;
  os << "collision_probability=" << p.collision_probability
     << ";confirm_contact=" << p.confirm_contact << ";confirm_collision=" << p.confirm_collision
     << ";hold_ms=" << p.hold_ms;
  return os.str();
}

/// Throws unless `p` can run: a probability in [0, 1], 1..100000 confirmations, a hold of
/// 0..10^8 ms (the flags of cacc-replay take the same ranges).
inline void check_operating_point(const OperatingPoint& p, const std::string& where) {
  if (!(p.collision_probability >= 0 && p.collision_probability <= 1))
    throw Error(where + ": collision_probability " + std::to_string(p.collision_probability) +
                " is not in [0, 1]");
  for (const auto& [name, v] : {std::pair{"confirm_contact", p.confirm_contact},
                                {"confirm_collision", p.confirm_collision}})
    if (v < 1 || v > 100000)
      throw Error(where + ": " + name + " " + std::to_string(v) + " is not in 1..100000");
  if (p.hold_ms < 0 || p.hold_ms > 100000000)
    throw Error(where + ": hold_ms " + std::to_string(p.hold_ms) + " is not in 0..100000000");
}

/// Parses and checks a to_string() text (every key once, none unknown); errors begin with
/// `where`, the file that said it.
inline OperatingPoint parse_operating_point(const std::string& s, const std::string& where) {
  OperatingPoint p;
  const std::string what = where + ": operating_point '" + s + "'";
  std::map<std::string, std::string> seen;
  std::stringstream ss(s);
  for (std::string item; std::getline(ss, item, ';');) {
    const auto eq = item.find('=');
    if (eq == std::string::npos) throw Error(what + ": expected key=value pairs");
    if (!seen.emplace(item.substr(0, eq), item.substr(eq + 1)).second)
      throw Error(what + ": " + item.substr(0, eq) + " is given twice");
  }
  const auto integer = [&](const std::string& k, int& out) {
    const long long x = parse_integer(seen.at(k), what + ": " + k);
    if (x < -1000000000LL || x > 1000000000LL) throw Error(what + ": " + k + " is out of range");
    out = int(x);
  };
  for (const auto& [k, v] : seen) {
    if (k == "collision_probability")
      p.collision_probability = float(parse_real(v, what + ": " + k));
    else if (k == "confirm_contact")
      integer(k, p.confirm_contact);
    else if (k == "confirm_collision")
      integer(k, p.confirm_collision);
    else if (k == "hold_ms")
      integer(k, p.hold_ms);
    else
      throw Error(what + ": unknown key '" + k + "'");
  }
  check_operating_point(p, where);
  return p;
}

/// Ticks of `period_ms` that last `ms` (rounded up: a hold is never shorter than asked).
constexpr int ticks_of_ms(int ms, int period_ms) noexcept {
  return period_ms > 1 ? (ms + period_ms - 1) / period_ms : ms;
}

/// The debouncer's part of an operating point (the Collision probability is the classifier's:
/// StreamConfig::collision_probability), for a loop ticking every `period_ms` (1: 1 kHz). The
/// confirmations count classifications, which are ticks of the model's own rate.
inline DebounceConfig debounce_config(const OperatingPoint& p, int period_ms = 1) {
  DebounceConfig c;
  c.confirm[1] = p.confirm_contact, c.confirm[2] = p.confirm_collision;
  c.hold_ticks = ticks_of_ms(p.hold_ms, period_ms);
  return c;
}

/// The class the loop calls a window with probabilities `p` (No Contact, Contact, Collision,
/// and any later class counted as Collision): its likeliest class, except that a Collision whose
/// probability stays below `collision_probability` (0: plain argmax) becomes the likelier of the
/// other two. A two-class network's `p` (No Contact, Collision) gives 2 or 0, its class ids
/// (ClassSet::two). The rule of StreamingClassifier and of cacc-predict on logs.
inline int window_class(std::span<const float> p, float collision_probability) noexcept {
  if (p.size() == 2) { // No Contact, Collision (a two-class network: ClassSet::two)
    const bool collision =
        p[1] > p[0] && (collision_probability <= 0 || p[1] >= collision_probability);
    return collision ? 2 : 0;
  }
  int c = int(std::max_element(p.begin(), p.end()) - p.begin());
  if (c > 2) c = 2;
  if (c == 2 && collision_probability > 0) {
    float coll = 0;
    for (std::size_t k = 2; k < p.size(); ++k) coll += p[k];
    if (coll < collision_probability) c = p[1] > p[0] ? 1 : 0;
  }
  return c;
}

} // namespace cacc::rt
