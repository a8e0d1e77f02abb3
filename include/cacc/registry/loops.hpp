#pragma once
/// \file
/// The real-time loop over a whole log, as cacc-replay, cacc-calibrate and cacc-predict run it:
/// the streaming classifier of every (network, representation) pair of the catalogue
/// (catalogue.hpp), one tick per sample, at the log's rate or as fast as it goes. A model file
/// opened once (networks.hpp) gives its loop. The loops are instantiated once in a program, by
/// CACC_REGISTRY_LOOPS (instantiate.hpp); this header only declares them.
#include "cacc/core/error.hpp"
#include "cacc/core/topology.hpp"
#include "cacc/core/torque_log.hpp"
#include "cacc/core/weights.hpp"
#include "cacc/data/windows.hpp"
#include "cacc/io/model_file.hpp"
#include "cacc/realtime/recipe.hpp"
#include "cacc/realtime/replay.hpp"
#include "cacc/realtime/stream.hpp"
#include "cacc/registry/catalogue.hpp"
#include "cacc/registry/networks.hpp"

#include <algorithm>
#include <span>
#include <string>
#include <vector>

namespace cacc::registry {

using catalogue::loop_joints; ///< the joints of one-joint networks' loops

/// What the loop did on each tick (the paced driver's record).
using LoopRun = rt::ReplayRun;

/// Runs a log through the loop of a network (one member) or an ensemble (its members' mean
/// probabilities); `paced`: at the log's rate (1 kHz: a tick a millisecond) with absolute
/// deadlines, else as fast as it can. The log is at the model's rate (ModelLoop::spec).
using LoopFn = LoopRun (*)(const TorqueLog&, std::span<const Weights> members,
                           const rt::StreamConfig&, bool paced);

/// A (network, representation) pair compiled in, and its loop per schedule (nullptr: not on offer).
struct CompiledLoop {
  std::string net;
  Topology (*topology)();
  std::string representation;
  LoopFn round_robin, all_joints, whole_arm;
  /// The joints a tick takes: a whole-arm network's own; a one-joint network's loop takes any
  /// arm of 1 to this many.
  int joints = loop_joints;
};

/// Every compiled loop: defined by CACC_REGISTRY_LOOPS (instantiate.hpp) in one translation unit.
std::span<const CompiledLoop> compiled_loops();

/// "ThesisNet with thesis, ..." for messages.
inline std::string compiled_loops_list() {
  std::string s;
  for (const auto& c : compiled_loops())
    s += std::string(s.empty() ? "" : ", ") + c.net + " with " + c.representation;
  return s;
}

/// A model file with the loop that runs it.
struct ModelLoop {
  io::Model model;
  ModelRecipe recipe;           ///< parsed once, when the model was opened
  std::vector<Weights> members; ///< model.all(): what `run` takes
  Topology topology;            ///< the compiled network's
  std::string net;
  std::string schedule; ///< round-robin | all-joints | whole-arm
  LoopFn run = nullptr;
  /// The joints a tick takes: a whole-arm network's own (exactly); a one-joint network's loop,
  /// any arm of 1 to this many.
  int joints = loop_joints;
  /// One window of all joints (the representation's): the whole-arm schedule, the only one such
  /// a network's loop has.
  bool whole_arm_window() const noexcept { return schedule == "whole-arm"; }

  /// Its windows: rate, length, lead (the recipe's).
  const data::WindowSpec& spec() const noexcept { return recipe.window; }
  /// Refuses a log this loop cannot score, naming `path`: unlabelled (`task`: "calibration",
  /// what needs the labels), not of the loop's joints, or shorter than one window.
  void check_labelled(const TorqueLog& l, const std::string& path, const std::string& task) const {
    if (l.label.empty()) throw Error(path + ": no /label: " + task + " needs labelled logs");
    check_joints(l, path);
    if (l.samples() < std::size_t(spec().length))
      throw Error(path + ": shorter than one window of " + std::to_string(spec().length) +
                  " samples");
  }
  /// Refuses a log of another joint count than the loop's (a one-joint network's: more than it
  /// takes), naming both.
  void check_joints(const TorqueLog& l, const std::string& path) const {
    if (whole_arm_window() ? l.joints() != std::size_t(joints)
                           : l.joints() < 1 || l.joints() > std::size_t(joints))
      throw Error(path + ": " + std::to_string(l.joints()) + " joints (" +
                  joint_ids_str(l.joint_ids) + "); the model's loop (" + net + ") takes " +
                  (whole_arm_window() ? "" : "1 to ") + std::to_string(joints) +
                  (recipe.joint_ids.empty() ? "" : " (" + joint_ids_str(recipe.joint_ids) + ")"));
  }
  /// The log read at `path` as the loop takes it: its columns in the model's joint order
  /// (matched by id: data::select_joints; refused naming both when it lacks one of the model's
  /// joints), and one sample a tick (refused at the first gap in time_ms).
  TorqueLog joints_of(TorqueLog log, const std::string& path) const {
    check_joints(log, path);
    data::check_no_gaps(log, recipe.window.period_ms, path);
    return data::select_joints(std::move(log), recipe.joint_ids, path, "the model");
  }
  /// The loop's configuration at the recipe's operating point and rate.
  rt::StreamConfig config() const { return rt::stream_config(recipe); }
};

/// The loop of an opened model: the network it fits, the representation its recipe names, and
/// `schedule`, or where that is empty the most each tick the network allows. Errors name `path`,
/// or the schedule, and what is compiled in.
inline ModelLoop loop_for(OpenedModel o, const std::string& path,
                          const std::string& schedule = {}) {
  ModelLoop out;
  out.net = o.entry->name;
  out.topology = o.entry->topology;
  out.model = std::move(o.model);
  out.recipe = std::move(o.recipe);
  out.members = out.model.all();
  const std::string& rep = out.recipe.representation;
  const auto loops = compiled_loops();
  const auto it = std::find_if(loops.begin(), loops.end(), [&](const auto& c) {
    return c.net == out.net && c.representation == rep;
  });
  if (it == loops.end()) {
    const bool net_in_loop =
        std::any_of(loops.begin(), loops.end(), [&](const auto& c) { return c.net == out.net; });
    throw Error(
        path + ": " +
        (net_in_loop ? "representation '" + rep + "' of " + out.net : "its network " + out.net) +
        " is not compiled into the loop (" + compiled_loops_list() + ")");
  }
  out.schedule = !schedule.empty() ? schedule
                 : it->whole_arm   ? "whole-arm"
                 : it->all_joints  ? "all-joints"
                                   : "round-robin";
  out.joints = it->joints;
  out.run = out.schedule == "whole-arm"     ? it->whole_arm
            : out.schedule == "all-joints"  ? it->all_joints
            : out.schedule == "round-robin" ? it->round_robin
                                            : nullptr;
  if (!out.run)
    throw Error("--schedule " + out.schedule + " does not suit " + out.net +
                (out.net == "ThesisNet" ? " (0.4 ms a joint: one joint a tick, round-robin)"
                 : it->whole_arm        ? " (one window of the whole arm: whole-arm)"
                                        : " (round-robin or all-joints)"));
  return out;
}

/// open_model(path), then its loop.
inline ModelLoop loop_for(const std::string& path, const std::string& schedule = {}) {
  return loop_for(open_model(path), path, schedule);
}

} // namespace cacc::registry
