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

/// What cacc-train trains on a thesis-format directory when --net is not given: the recipe that
/// validated best on the thesis data (docs/models.md, "The default recipe"). Each part applies
/// only where its own flag is not given; `--init none` keeps the recipe without its start,
/// `--no-augment` without augmentation.
struct Recipe {
  std::string net;                 ///< a TrainNet's name
  int epochs = 0, ensemble = 1;    ///< --epochs, --ensemble
  bool augment = false;            ///< --augment
  std::string (*init)() = nullptr; ///< the shipped model it fine-tunes (--init), nullptr: none
};

/// Parses the flags (--help lists them), loads the dataset and trains the chosen network (on a
/// thesis-format directory with no --net: `thesis_recipe`'s, when given).
int train_main(int argc, char** argv, std::span<const TrainNet> nets, const std::string& about,
               const Recipe* thesis_recipe = nullptr);

} // namespace cacc::apps
