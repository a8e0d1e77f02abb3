// The compiled loops of replay_loop.hpp. The counting allocator replaces this program's
// operator new and malloc: every program that runs the loop links this file, and only once.
#include "cacc/realtime/counting_allocator.hpp"

#include "cacc/layers/layers.hpp"
#include "common/replay_loop.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>

namespace cacc::apps {

namespace {

constexpr int J = loop_joints;

template <class Net, class Repr, int PerTick>
LoopRun run_loop(const io::TorqueLog& log, std::span<const Weights> members,
                 const rt::StreamConfig& cfg, bool paced) {
  using Clf = rt::StreamingClassifier<Net, Repr, J, PerTick>;
  auto clf = std::make_unique<Clf>(members, cfg);
  // A tick every sample period of the log (1 ms at 1 kHz), which is the model's rate.
  return rt::replay(
      *clf, log.tau, log.sample_rate_hz, paced, [] { rt::start_counting_allocations(); },
      [] { return rt::stop_counting_allocations(); });
}

/// The loop of a schedule the catalogue offers, or none (and nothing instantiated).
template <class Net, class Repr, int PerTick, bool Offered>
LoopFn loop_if() {
  if constexpr (Offered)
    return &run_loop<Net, Repr, PerTick>;
  else
    return nullptr;
}

/// One entry per (network, representation) pair of the catalogue, with a loop per schedule it
/// offers.
const std::vector<CompiledLoop> loops = [] {
  std::vector<CompiledLoop> v;
  catalogue::for_each_index([&]<std::size_t I>() {
    using E = catalogue::at<I>;
    using Net = typename E::Net;
    std::apply(
        [&]<class... L>(L...) {
          (v.push_back(
               {std::string(E::name), &Net::topology, L::R::name,
                loop_if<Net, typename L::R, 1, bool(L::schedules & catalogue::round_robin)>(),
                loop_if<Net, typename L::R, J, bool(L::schedules & catalogue::all_joints)>(),
                loop_if<Net, typename L::R, 1, bool(L::schedules & catalogue::whole_arm)>()}),
           ...);
        },
        typename E::loops{});
  });
  return v;
}();

} // namespace

std::span<const CompiledLoop> compiled_loops() { return loops; }

std::string compiled_loops_list() {
  std::string s;
  for (const auto& c : loops)
    s += std::string(s.empty() ? "" : ", ") + c.net + " with " + c.representation;
  return s;
}

std::string fault_line(const LoopRun& r, const io::TorqueLog& log) {
  std::int64_t first = -1;
  for (std::size_t i = 0; i < r.fault.size() && first < 0; ++i)
    if (r.fault[i]) first = log.time_ms[i];
  return "sensor_fault_ticks=" + std::to_string(r.fault_ticks) +
         " first_ms=" + std::to_string(first) + "\n";
}

std::string detection_lines(const eval::Detection& d, const std::string& prefix,
                            const std::string& suffix, bool counts) {
  char b[512];
  std::snprintf(b, sizeof b,
                "%sdetection_delay_ms median=%.1f p95=%.1f%s\n%scollision_recall=%.4f%s\n"
                "%sfalse_alarms_per_min=%.3f%s\n",
                prefix.c_str(), d.delay_median(), d.delay_p95(), suffix.c_str(), prefix.c_str(),
                d.recall(), suffix.c_str(), prefix.c_str(), d.false_alarms_per_min(),
                suffix.c_str());
  std::string s = b;
  if (counts) {
    std::snprintf(b, sizeof b, "collisions=%zu found=%zu false_alarms=%zu minutes=%.3f\n",
                  d.collisions, d.found(), d.alarms, d.minutes);
    s += b;
  }
  return s;
}

ModelLoop loop_for(OpenedModel o, const std::string& path, const std::string& schedule) {
  ModelLoop out;
  out.net = o.entry->name;
  out.topology = o.entry->topology;
  out.model = std::move(o.model);
  out.recipe = std::move(o.recipe);
  out.members = out.model.all();
  const std::string& rep = out.recipe.representation;
  const auto it = std::find_if(std::begin(loops), std::end(loops), [&](const auto& c) {
    return c.net == out.net && c.representation == rep;
  });
  if (it == std::end(loops)) {
    const bool net_in_loop = std::any_of(std::begin(loops), std::end(loops),
                                         [&](const auto& c) { return c.net == out.net; });
    throw Error(
        path + ": " +
        (net_in_loop ? "representation '" + rep + "' of " + out.net : "its network " + out.net) +
        " is not compiled into the loop (" + compiled_loops_list() + ")");
  }
  out.schedule = !schedule.empty() ? schedule
                 : it->whole_arm   ? "whole-arm"
                 : it->all_joints  ? "all-joints"
                                   : "round-robin";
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

ModelLoop loop_for(const std::string& path, const std::string& schedule) {
  return loop_for(open_model(path), path, schedule);
}

void ModelLoop::check_labelled(const io::TorqueLog& l, const std::string& path,
                               const std::string& task) const {
  if (l.label.empty()) throw Error(path + ": no /label: " + task + " needs labelled logs");
  if (l.joints() != std::size_t(loop_joints))
    throw Error(path + ": " + std::to_string(l.joints()) + " joints; the loop is compiled for " +
                std::to_string(loop_joints));
  if (l.samples() < std::size_t(spec().length))
    throw Error(path + ": shorter than one window of " + std::to_string(spec().length) +
                " samples");
}

} // namespace cacc::apps
