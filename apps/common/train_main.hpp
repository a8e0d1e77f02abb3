#pragma once
// cacc-train's whole command line over a set of compiled networks: cacc-train passes ThesisNet
// and TunedNet, a cacc-tune trial trainer its one candidate.
#include "cacc/core/torque_log.hpp"
#include "cacc/jobs/net_ops.hpp"

#include <span>
#include <string>
#include <vector>

namespace cacc::jobs {
struct DefaultRecipe; // train_options.hpp (not included: a trial trainer compiles its network only)
}

namespace cacc::apps {

/// Writes the operating point chosen on `logs` (files `paths`, labelled, of the model's joints,
/// rate and classes) into the model file `model`, at most `max_alarms_per_min` false alarms a
/// minute (cacc-train --validation-logs; a program that compiles the real-time loops has one).
using CalibrateFn = void (*)(const std::string& model, std::vector<TorqueLog> logs,
                             const std::vector<std::string>& paths, double max_alarms_per_min);

/// Parses the flags (--help lists them), loads the dataset (or cuts the whole-arm windows of
/// --logs) and trains the chosen network (on a thesis-format directory with no --net:
/// `thesis_recipe`'s, when given); with --validation-logs, `calibrate` chooses the operating point.
int train_main(int argc, char** argv, std::span<const jobs::TrainNet> nets,
               const std::string& about, const jobs::DefaultRecipe* thesis_recipe = nullptr,
               CalibrateFn calibrate = nullptr);

} // namespace cacc::apps
