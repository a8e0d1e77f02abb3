#pragma once
// cacc-train's whole command line over a set of compiled networks: cacc-train passes ThesisNet
// and TunedNet, a cacc-tune trial trainer its one candidate.
#include "cacc/core/topology.hpp"
#include "net_ops.hpp"

#include <span>
#include <string>

namespace cacc::apps {

struct TrainNet {
  std::string name, type; ///< a short name (--net) and the C++ type
  Topology (*topology)();
  int (*run)(const TrainArgs&, const TrainData&);
  Latency (*latency)(int threads); ///< batch-1 inference latency of the network type
  std::vector<float> (*predict)(const Weights&, const std::vector<float>&);
};

/// The entry of network type Net (its run_training, inference_latency and predict_probabilities
/// instantiated in one train_*.cpp).
template <class Net>
TrainNet train_net(std::string name, std::string type) {
  return {std::move(name),    std::move(type),         &Net::topology,
          &run_training<Net>, &inference_latency<Net>, &predict_probabilities<Net>};
}

/// Parses the flags (--help lists them), loads the dataset and trains the chosen network.
int train_main(int argc, char** argv, std::span<const TrainNet> nets, const std::string& about);

} // namespace cacc::apps
