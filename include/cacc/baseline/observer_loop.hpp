#pragma once
/// \file
/// The observer threshold baseline in the real-time loop's shape (cacc-replay
/// --baseline-train-logs): cheap enough to judge every joint on every tick, each on its window
/// ending at the tick, debounced as the network's classifications are, so that its detection is
/// scored by the same rules beside the network's.
#include "cacc/baseline/observer_threshold.hpp"
#include "cacc/core/torque_log.hpp"
#include "cacc/dsp/window_spec.hpp"
#include "cacc/realtime/debounce.hpp"

#include <cstdint>
#include <vector>

namespace cacc::baseline {

/// The debounced arm state per tick of `log` (any number of joints up to rt::max_joints) under the
/// fitted thresholds `ob`.
inline std::vector<std::uint8_t> observer_states(const TorqueLog& log, const ObserverThreshold& ob,
                                                 const dsp::WindowSpec& spec,
                                                 const rt::DebounceConfig& cfg) {
  const int J = int(log.joints());
  if (J > rt::max_joints)
    throw Error("the observer loop takes at most " + std::to_string(rt::max_joints) + " joints");
  std::vector<std::uint8_t> state(log.samples(), 0);
  rt::Debouncer<rt::max_joints> d(cfg);
  const std::size_t len = std::size_t(spec.length);
  for (std::size_t i = 0; i < log.samples(); ++i) {
    if (i + 1 >= len) {
      const std::int64_t ms = log.time_ms[i + 1 - len] + spec.lead_ms();
      for (int j = 0; j < J; ++j) d.classified(j, ob.classify(log, std::size_t(j), ms, spec), i);
    }
    state[i] = std::uint8_t(d.update(std::int64_t(i)));
  }
  return state;
}

} // namespace cacc::baseline
