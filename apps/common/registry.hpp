#pragma once
// The networks compiled into the apps, and loading a model file into whichever one it fits.
#include "cacc/core/any_network.hpp"
#include "cacc/io/model_file.hpp"

#include <cstddef>
#include <memory>
#include <string>
#include <vector>

namespace cacc::apps {

struct NetworkEntry {
  std::string name;
  std::string type; ///< its C++ type, e.g. "cacc::models::ThesisNet" (for generated code)
  Topology topology;
  std::unique_ptr<AnyNetwork> (*make)(const Weights&, int threads);
};

/// The entry of network type Net (it instantiates Net: call it in Net's own translation unit).
template <class Net>
NetworkEntry network_entry(std::string name, std::string type) {
  return {std::move(name), std::move(type), Net::topology(),
          [](const Weights& w, int threads) -> std::unique_ptr<AnyNetwork> {
            return std::make_unique<NetworkModel<Net>>(w, threads);
          }};
}

/// The entry of catalogue network I (catalogue.hpp), defined in the translation unit CMake
/// generates for it (catalogue_net_I.cpp: the one place that instantiates the network).
template <std::size_t I>
NetworkEntry catalogue_network();

/// Every network of the catalogue, in its order.
const std::vector<NetworkEntry>& compiled_networks();

/// The compiled network whose topology the model file at `model_path` has; throws cacc::Error
/// naming the file and the networks on offer when none fits.
const NetworkEntry& network_of(const std::string& model_path);

struct LoadedNetwork {
  std::string name; ///< the compiled network it runs on, e.g. "ThesisNet"
  io::ModelInfo info;
  std::unique_ptr<AnyNetwork> net;
};

/// Loads a model file into the compiled network whose topology it has (an ensemble's members into
/// one EnsembleNetwork); throws cacc::Error naming the file and the networks on offer when none
/// fits. Batches are split over `threads` threads.
LoadedNetwork load_network(const std::string& model_path, int threads = 1);

} // namespace cacc::apps
