#pragma once
// The real-time loop over a whole log, as cacc-replay, cacc-calibrate and cacc-predict run it: the
// streaming classifier of every (network, representation) pair compiled into cacc, one tick per
// sample, each instantiated once (replay_loop.cpp, which also counts the loop's heap allocations);
// the pairs and their schedules are the catalogue's (catalogue.hpp).
#include "catalogue.hpp"
#include "registry.hpp"

#include "cacc/core/topology.hpp"
#include "cacc/core/weights.hpp"
#include "cacc/data/windows.hpp"
#include "cacc/eval/detection.hpp"
#include "cacc/io/log_file.hpp"
#include "cacc/io/model_file.hpp"
#include "cacc/realtime/replay.hpp"
#include "cacc/realtime/stream.hpp"

#include <cstdint>
#include <span>
#include <string>
#include <vector>

namespace cacc::apps {

using catalogue::loop_joints; ///< the streaming classifiers are compiled for 7 joints

/// What the loop did on each tick (the paced driver's record).
using LoopRun = rt::ReplayRun;

/// Runs a log through the loop of a network (one member) or an ensemble (its members' mean
/// probabilities); `paced`: at the log's rate (1 kHz: a tick a millisecond) with absolute
/// deadlines, else as fast as it can. The log is at the model's rate (ModelLoop::spec).
using LoopFn = LoopRun (*)(const io::TorqueLog&, std::span<const Weights> members,
                           const rt::StreamConfig&, bool paced);

/// A (network, representation) pair compiled in, and its loop per schedule (nullptr: not on offer).
struct CompiledLoop {
  std::string net;
  Topology (*topology)();
  std::string representation;
  LoopFn round_robin, all_joints, whole_arm;
};

std::span<const CompiledLoop> compiled_loops();
/// "ThesisNet with thesis, ..." for messages.
std::string compiled_loops_list();

/// A model file with the loop that runs it.
struct ModelLoop {
  io::Model model;
  ModelRecipe recipe;           ///< parsed once, when the model was opened
  std::vector<Weights> members; ///< model.all(): what `run` takes
  Topology topology;            ///< the compiled network's
  std::string net;
  std::string schedule; ///< round-robin | all-joints | whole-arm
  LoopFn run = nullptr;

  /// Its windows: rate, length, lead (the recipe's).
  const data::WindowSpec& spec() const noexcept { return recipe.window; }
  /// Refuses a log this loop cannot score, naming `path`: unlabelled (`task`: "calibration",
  /// what needs the labels), not of loop_joints joints, or shorter than one window.
  void check_labelled(const io::TorqueLog& log, const std::string& path,
                      const std::string& task) const;
  /// The log read at `path` as the loop takes it: its columns in the model's joint order
  /// (matched by id: data::select_joints; refused naming both when it lacks one of the model's
  /// joints), and one sample a tick (refused at the first gap in time_ms).
  io::TorqueLog joints_of(io::TorqueLog log, const std::string& path) const {
    data::check_no_gaps(log, recipe.window.period_ms, path);
    return data::select_joints(std::move(log), recipe.joint_ids, path, "the model");
  }
  /// The loop's configuration at the recipe's operating point and rate.
  rt::StreamConfig config() const { return rt::stream_config(recipe); }
};

/// The loop of an opened model: the network it fits, the representation its recipe names, and
/// `schedule`, or where that is empty the most each tick the network allows. Errors name `path`,
/// or the schedule, and what is compiled in.
ModelLoop loop_for(OpenedModel opened, const std::string& path, const std::string& schedule = {});
/// open_model(path), then its loop.
ModelLoop loop_for(const std::string& path, const std::string& schedule = {});

/// "sensor_fault_ticks=N first_ms=T" (T: the first faulty tick's time_ms, -1: none), the line
/// every program that runs the loop prints.
std::string fault_line(const LoopRun& r, const io::TorqueLog& log);

/// The detection lines the loop's programs print (cacc-replay, cacc-predict): "detection_delay_ms
/// median=M p95=P", "collision_recall=R", "false_alarms_per_min=F", each as
/// prefix + line + suffix; with `counts`, then "collisions=C found=N false_alarms=A minutes=M".
std::string detection_lines(const eval::Detection& d, const std::string& prefix = {},
                            const std::string& suffix = {}, bool counts = true);

} // namespace cacc::apps
