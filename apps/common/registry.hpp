#pragma once
// The networks compiled into the apps, and loading a model file into whichever one it fits.
#include "cacc/core/any_network.hpp"
#include "cacc/io/model_file.hpp"
#include "cacc/realtime/recipe.hpp"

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

/// The compiled network whose topology is `topology`; throws cacc::Error naming `where` (the
/// model file) and the networks on offer when none fits.
const NetworkEntry& network_for(const std::string& topology, const std::string& where);

/// A model file opened once: the compiled network it fits, its weights and its recipe (parsed
/// and checked here, the one place that reads it).
struct OpenedModel {
  const NetworkEntry* entry = nullptr;
  io::Model model;
  ModelRecipe recipe;
};

/// Opens the model file at `path` into the compiled network whose topology it has; throws
/// cacc::Error naming the file (and the networks on offer when none fits, or the recipe's
/// attribute that does not parse).
OpenedModel open_model(const std::string& path);

struct LoadedNetwork {
  std::string name; ///< the compiled network it runs on, e.g. "ThesisNet"
  io::ModelInfo info;
  ModelRecipe recipe;
  std::unique_ptr<AnyNetwork> net;
};

/// An opened model's network (an ensemble's members in one EnsembleNetwork: their mean
/// probabilities). Batches are split over `threads` threads.
LoadedNetwork load_network(OpenedModel opened, int threads = 1);
/// open_model, then load_network.
LoadedNetwork load_network(const std::string& model_path, int threads = 1);

} // namespace cacc::apps
