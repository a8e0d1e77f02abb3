// cacc-train: train a compiled network on a dataset (thesis format or HDF5 tensors).
//   cacc-train --dataset DIR --model OUT.h5 [--inner-optimiser adam|sgd|rms] [--kfold 5] ...
#include "cacc/jobs/train_nets.hpp"
#include "cacc/jobs/train_options.hpp"
#include "cacc/registry/calibrate.hpp"
#include "common/default_model.hpp"
#include "common/train_main.hpp"

#include <cstdio>

using namespace cacc;

namespace {
/// --validation-logs: the operating point chosen on them, written into the model (train_main
/// moves it into place).
void calibrate(const std::string& model, std::vector<TorqueLog> logs,
               const std::vector<std::string>& paths, double max_alarms_per_min) {
  const auto c = registry::calibrate_model_file(model, std::move(logs), paths, max_alarms_per_min);
  const auto& r = c.rows[*c.chosen];
  std::printf("operating_point=%s\n", rt::to_string(r.point).c_str());
  std::printf("validation collision_recall=%.4f false_alarms_per_min=%.3f delay_median_ms=%.1f "
              "delay_p95_ms=%.1f collisions=%zu found=%zu false_alarms=%zu minutes=%.3f\n",
              r.detection.recall(), r.detection.false_alarms_per_min(), r.detection.delay_median(),
              r.detection.delay_p95(), r.detection.collisions, r.detection.found(),
              r.detection.alarms, r.detection.minutes);
}
} // namespace

int main(int argc, char** argv) {
  // The default recipe on a thesis-format directory (docs/models.md, "The default recipe"): the
  // one that validated best on the thesis data's grouped, leave-pair-out and leave-one-run-out
  // folds: ProfileNet members fine-tuned from the shipped simulator-trained image model.
  static const jobs::DefaultRecipe recipe{.net = "profile",
                                          .epochs = 12,
                                          .ensemble = 5,
                                          .augment = true,
                                          .init = &apps::default_image_model};
  return apps::train_main(
      argc, argv, jobs::catalogue_train_nets(),
      "cacc-train: train a network on spectrogram windows (thesis-format dataset or HDF5 "
      "tensors; --net profile reads each window's spectrum profile, --net profile_arm and "
      "profile_arm_detrend the whole arm's), with early stopping on a validation split by joint "
      "and time block",
      &recipe, &calibrate);
}
