#pragma once
// The networks compiled into the apps, and loading a model file into whichever one it fits.
#include "cacc/core/any_network.hpp"
#include "cacc/io/model_file.hpp"

#include <memory>
#include <string>
#include <vector>

namespace cacc::apps {

struct NetworkEntry {
  std::string name;
  std::string type; ///< its C++ type, e.g. "cacc::models::ThesisNet" (for generated code)
  Topology topology;
  std::unique_ptr<AnyNetwork> (*make)(const Weights&);
};

/// The entry of network type Net (call it in Net's own net_*.cpp: it instantiates Net).
template <class Net>
NetworkEntry network_entry(std::string name, std::string type) {
  return {std::move(name), std::move(type), Net::topology(),
          [](const Weights& w) -> std::unique_ptr<AnyNetwork> {
            return std::make_unique<NetworkModel<Net>>(w);
          }};
}

/// Every network compiled into this program (each instantiated in its own net_*.cpp).
const std::vector<NetworkEntry>& compiled_networks();

struct LoadedNetwork {
  std::string name; ///< the compiled network it runs on, e.g. "ThesisNet"
  io::ModelInfo info;
  std::unique_ptr<AnyNetwork> net;
};

/// Loads a model file into the compiled network whose topology it has; throws cacc::Error naming
/// the file and the networks on offer when none fits.
LoadedNetwork load_network(const std::string& model_path);

} // namespace cacc::apps
