// cacc-train: train a compiled network on a dataset (thesis format or HDF5 tensors).
//   cacc-train --dataset DIR --model OUT.h5 [--inner-optimiser adam|sgd|rms] [--kfold 5] ...
#include "cacc/jobs/train_nets.hpp"
#include "cacc/jobs/train_options.hpp"
#include "common/default_model.hpp"
#include "common/train_main.hpp"

using namespace cacc;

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
      &recipe);
}
