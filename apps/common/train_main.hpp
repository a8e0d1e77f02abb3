#pragma once
// cacc-train's whole command line over a set of compiled networks: cacc-train passes ThesisNet
// and TunedNet, a cacc-tune trial trainer its one candidate.
#include "net_ops.hpp"

#include <span>
#include <string>

namespace cacc::apps {

struct TrainNet {
  std::string name, type; ///< a short name (--net) and the C++ type
  NetOps (*ops)();        ///< net_ops<Net>, instantiated in one train_*.cpp
};

/// The entry of network type Net.
template <class Net>
TrainNet train_net(std::string name, std::string type) {
  return {std::move(name), std::move(type), &net_ops<Net>};
}

/// Parses the flags (--help lists them), loads the dataset and trains the chosen network.
int train_main(int argc, char** argv, std::span<const TrainNet> nets, const std::string& about);

} // namespace cacc::apps
