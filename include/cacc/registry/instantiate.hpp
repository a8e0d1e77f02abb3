#pragma once
/// \file
/// Instantiating the catalogue's networks (networks.hpp, loops.hpp), each in one translation
/// unit:
///   - a network's inference: `CACC_REGISTRY_NETWORK(I)` in a file of its own per entry I;
///   - the real-time loops of every entry: `CACC_REGISTRY_LOOPS(start, stop)` in one file of the
///     program, with the two hooks that bracket the loop's ticks (cacc's programs count the heap
///     allocations there: realtime/counting_allocator.hpp, which that file includes).
#include "cacc/layers/layers.hpp"
#include "cacc/registry/loops.hpp"
#include "cacc/registry/networks.hpp"

#include <memory>
#include <tuple>
#include <vector>

namespace cacc::registry::detail {

/// The joints of a representation's loop: a whole-arm one's own, else catalogue::loop_joints.
template <class Repr>
inline constexpr int loop_joints_of = Repr::joints > 1 ? Repr::joints : catalogue::loop_joints;

template <class Net, class Repr, int PerTick, auto Start, auto Stop>
LoopRun run_loop(const TorqueLog& log, std::span<const Weights> members,
                 const rt::StreamConfig& cfg, bool paced) {
  using Clf = rt::StreamingClassifier<Net, Repr, loop_joints_of<Repr>, PerTick>;
  rt::StreamConfig c = cfg;
  if (Repr::joints == 1) c.joints = int(log.joints()); // a one-joint network: the log's arm
  auto clf = std::make_unique<Clf>(members, c);
  // A tick every sample period of the log (1 ms at 1 kHz), which is the model's rate.
  return rt::replay(*clf, log.tau, log.sample_rate_hz, paced, Start, Stop);
}

/// The loop of a schedule the catalogue offers, or none (and nothing instantiated).
template <class Net, class Repr, int PerTick, bool Offered, auto Start, auto Stop>
LoopFn loop_if() {
  if constexpr (Offered)
    return &run_loop<Net, Repr, PerTick, Start, Stop>;
  else
    return nullptr;
}

/// One entry per (network, representation) pair of the catalogue, with a loop per schedule it
/// offers.
template <auto Start, auto Stop>
std::vector<CompiledLoop> catalogue_loops() {
  std::vector<CompiledLoop> v;
  catalogue::for_each_index([&]<std::size_t I>() {
    using E = catalogue::at<I>;
    using Net = typename E::Net;
    std::apply(
        [&]<class... L>(L...) {
          (v.push_back({std::string(E::name), &Net::topology, L::R::name,
                        loop_if<Net, typename L::R, 1, bool(L::schedules & catalogue::round_robin),
                                Start, Stop>(),
                        loop_if<Net, typename L::R, loop_joints_of<typename L::R>,
                                bool(L::schedules & catalogue::all_joints), Start, Stop>(),
                        loop_if<Net, typename L::R, 1, bool(L::schedules & catalogue::whole_arm),
                                Start, Stop>(),
                        loop_joints_of<typename L::R>}),
           ...);
        },
        typename E::loops{});
  });
  return v;
}

} // namespace cacc::registry::detail

namespace cacc::registry {
/// The primary definition of catalogue_network (networks.hpp): instantiated for one I by
/// CACC_REGISTRY_NETWORK(I).
template <std::size_t I>
NetworkEntry catalogue_network() {
  using E = catalogue::at<I>;
  return network_entry<typename E::Net>(std::string(E::name), std::string(E::type));
}
} // namespace cacc::registry

/// Instantiates catalogue network I's inference and entry (networks.hpp).
#define CACC_REGISTRY_NETWORK(I)                                                                   \
  template ::cacc::registry::NetworkEntry cacc::registry::catalogue_network<I>();

/// Defines compiled_loops() (loops.hpp), instantiating every loop of the catalogue; `start()` and
/// `stop()` (returning the count reported as ReplayRun::allocations) bracket the ticks.
#define CACC_REGISTRY_LOOPS(start, stop)                                                           \
  std::span<const ::cacc::registry::CompiledLoop> cacc::registry::compiled_loops() {               \
    static const auto loops = ::cacc::registry::detail::catalogue_loops<start, stop>();            \
    return loops;                                                                                  \
  }
