#pragma once
// cacc-train's whole command line over a set of compiled networks: cacc-train passes ThesisNet
// and TunedNet, a cacc-tune trial trainer its one candidate.
#include "cacc/jobs/net_ops.hpp"

#include <span>
#include <string>

namespace cacc::jobs {
struct DefaultRecipe; // train_options.hpp (not included: a trial trainer compiles its network only)
}

namespace cacc::apps {

/// Parses the flags (--help lists them), loads the dataset and trains the chosen network (on a
/// thesis-format directory with no --net: `thesis_recipe`'s, when given).
int train_main(int argc, char** argv, std::span<const jobs::TrainNet> nets,
               const std::string& about, const jobs::DefaultRecipe* thesis_recipe = nullptr);

} // namespace cacc::apps
