#pragma once
// The real-time loop over a whole log, as cacc-replay and cacc-calibrate run it: the streaming
// classifier of every (network, representation) pair compiled into cacc, one tick per sample,
// each instantiated once (replay_loop.cpp, which also counts the loop's heap allocations).
#include "cacc/core/topology.hpp"
#include "cacc/core/weights.hpp"
#include "cacc/io/log_file.hpp"
#include "cacc/realtime/stream.hpp"

#include <cstdint>
#include <span>
#include <string>
#include <vector>

namespace cacc::apps {

inline constexpr int loop_joints = 7; ///< the streaming classifiers are compiled for 7 joints

/// What the loop did on each tick.
struct LoopRun {
  std::vector<float> latency_us;   ///< per tick
  std::vector<std::uint8_t> state; ///< debounced arm state per tick
  std::vector<std::int8_t> cls;    ///< per tick and joint: the class of its window, -1: none
  std::vector<float> p_collision;  ///< per tick and joint: its Collision probability
  long allocations = 0, deadline_misses = 0;
};

/// Runs a log through the loop; `paced`: at 1 kHz with absolute deadlines, else as fast as it can.
using LoopFn = LoopRun (*)(const io::TorqueLog&, const Weights&, const rt::StreamConfig&,
                           bool paced);

/// A (network, representation) pair compiled in, and its loop per schedule (nullptr: not on offer).
struct CompiledLoop {
  const char* net;
  Topology (*topology)();
  const char* representation;
  LoopFn round_robin, all_joints, whole_arm;
};

std::span<const CompiledLoop> compiled_loops();
/// "ThesisNet with thesis, ..." for messages.
std::string compiled_loops_list();

} // namespace cacc::apps
