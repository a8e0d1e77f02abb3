#include "registry.hpp"

#include "catalogue.hpp"

#include "cacc/data/model_metadata.hpp"

namespace cacc::apps {

const std::vector<NetworkEntry>& compiled_networks() {
  static const std::vector<NetworkEntry> all = [] {
    std::vector<NetworkEntry> v;
    catalogue::for_each_index([&]<std::size_t I>() { v.push_back(catalogue_network<I>()); });
    return v;
  }();
  return all;
}

const NetworkEntry& network_of(const std::string& model_path) {
  const std::string topology = io::read_model_info(model_path).topology;
  for (const auto& e : compiled_networks())
    if (e.topology.str() == topology) return e;
  std::string names;
  for (const auto& e : compiled_networks()) names += (names.empty() ? "" : ", ") + e.name;
  std::string topo = topology;
  if (topo.size() > 60) topo = topo.substr(0, 60) + "...";
  throw Error(model_path + ": its topology '" + topo +
              "' matches no network compiled into this program (compiled: " + names + ")");
}

LoadedNetwork load_network(const std::string& model_path, int threads) {
  const NetworkEntry& e = network_of(model_path);
  const io::Model m = io::load_model(model_path, e.topology);
  data::check_model_metadata(m.info.metadata, model_path);
  LoadedNetwork out;
  out.name = e.name;
  out.info = m.info;
  // An ensemble's members' probabilities are averaged.
  out.net = make_ensemble(m.all(), [&](const Weights& w) { return e.make(w, threads); });
  return out;
}

} // namespace cacc::apps
