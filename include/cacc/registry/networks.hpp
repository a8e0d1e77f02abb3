#pragma once
/// \file
/// The networks compiled into a program (the catalogue, catalogue.hpp), and a model file opened
/// once into whichever of them it fits: its network, its weights and its recipe.
///
/// Header-only, but a network is instantiated in one translation unit of its own: there
/// `#include "cacc/registry/instantiate.hpp"` and `CACC_REGISTRY_NETWORK(I)` for catalogue entry
/// I (cacc's apps have CMake generate one such file per entry, so the two cores compile them in
/// parallel). Everything here only declares them.
#include "cacc/core/any_network.hpp"
#include "cacc/core/error.hpp"
#include "cacc/io/model_file.hpp"
#include "cacc/realtime/recipe.hpp"
#include "cacc/registry/catalogue.hpp"

#include <cstddef>
#include <memory>
#include <string>
#include <vector>

namespace cacc::registry {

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

/// The entry of catalogue network I: declared here, defined by CACC_REGISTRY_NETWORK(I)
/// (instantiate.hpp) in the one translation unit that instantiates the network.
template <std::size_t I>
NetworkEntry catalogue_network();

/// Every network of the catalogue, in its order.
inline const std::vector<NetworkEntry>& compiled_networks() {
  static const std::vector<NetworkEntry> all = [] {
    std::vector<NetworkEntry> v;
    catalogue::for_each_index([&]<std::size_t I>() { v.push_back(catalogue_network<I>()); });
    return v;
  }();
  return all;
}

/// The compiled network whose topology is `topology`; throws cacc::Error naming `where` (the
/// model file) and the networks on offer when none fits.
inline const NetworkEntry& network_for(const std::string& topology, const std::string& where) {
  for (const auto& e : compiled_networks())
    if (e.topology.str() == topology) return e;
  std::string names;
  for (const auto& e : compiled_networks()) names += (names.empty() ? "" : ", ") + e.name;
  std::string topo = topology;
  if (topo.size() > 60) topo = topo.substr(0, 60) + "...";
  throw Error(where + ": its topology '" + topo +
              "' matches no network compiled into this program (compiled: " + names + ")");
}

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
inline OpenedModel open_model(const std::string& path) {
  OpenedModel o;
  o.model = io::load_model_for(path, [&](const io::ModelInfo& info) -> const Topology& {
    o.entry = &network_for(info.topology, path);
    return o.entry->topology;
  });
  o.recipe = recipe_of(o.model.info.metadata, o.model.info.classes, path);
  return o;
}

struct LoadedNetwork {
  std::string name; ///< the compiled network it runs on, e.g. "ThesisNet"
  io::ModelInfo info;
  ModelRecipe recipe;
  std::unique_ptr<AnyNetwork> net;
};

/// An opened model's network (an ensemble's members in one EnsembleNetwork: their mean
/// probabilities). Batches are split over `threads` threads.
inline LoadedNetwork load_network(OpenedModel o, int threads = 1) {
  LoadedNetwork out;
  out.name = o.entry->name;
  const NetworkEntry& e = *o.entry;
  out.net = make_ensemble(o.model.all(), [&](const Weights& w) { return e.make(w, threads); });
  out.info = std::move(o.model.info);
  out.recipe = std::move(o.recipe);
  return out;
}

/// open_model, then load_network.
inline LoadedNetwork load_network(const std::string& model_path, int threads = 1) {
  return load_network(open_model(model_path), threads);
}

} // namespace cacc::registry
