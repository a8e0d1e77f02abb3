#include "registry.hpp"

#include "catalogue.hpp"

namespace cacc::apps {

const std::vector<NetworkEntry>& compiled_networks() {
  static const std::vector<NetworkEntry> all = [] {
    std::vector<NetworkEntry> v;
    catalogue::for_each_index([&]<std::size_t I>() { v.push_back(catalogue_network<I>()); });
    return v;
  }();
  return all;
}

const NetworkEntry& network_for(const std::string& topology, const std::string& where) {
  for (const auto& e : compiled_networks())
    if (e.topology.str() == topology) return e;
  std::string names;
  for (const auto& e : compiled_networks()) names += (names.empty() ? "" : ", ") + e.name;
  std::string topo = topology;
  if (topo.size() > 60) topo = topo.substr(0, 60) + "...";
  throw Error(where + ": its topology '" + topo +
              "' matches no network compiled into this program (compiled: " + names + ")");
}

OpenedModel open_model(const std::string& path) {
  OpenedModel o;
  o.model = io::load_model_for(path, [&](const io::ModelInfo& info) -> const Topology& {
    o.entry = &network_for(info.topology, path);
    return o.entry->topology;
  });
  o.recipe = recipe_of(o.model.info.metadata, o.model.info.classes, path);
  return o;
}

LoadedNetwork load_network(OpenedModel o, int threads) {
  LoadedNetwork out;
  out.name = o.entry->name;
  const NetworkEntry& e = *o.entry;
  out.net = make_ensemble(o.model.all(), [&](const Weights& w) { return e.make(w, threads); });
  out.info = std::move(o.model.info);
  out.recipe = std::move(o.recipe);
  return out;
}

LoadedNetwork load_network(const std::string& model_path, int threads) {
  return load_network(open_model(model_path), threads);
}

} // namespace cacc::apps
