// cacc-train: train a compiled network on a dataset (thesis format or HDF5 tensors).
//   cacc-train --dataset DIR --model OUT.h5 [--inner-optimiser adam|sgd|rms] [--kfold 5] ...
#include "common/train_main.hpp"
#include "common/train_nets.hpp"

using namespace cacc;

int main(int argc, char** argv) {
  const apps::TrainNet nets[] = {
      apps::train_net<models::ThesisNet>("thesis", "cacc::models::ThesisNet"),
      apps::train_net<models::TunedNet>("tuned", "cacc::models::TunedNet"),
      apps::train_net<models::ProfileNet>("profile", "cacc::models::ProfileNet"),
      apps::train_net<models::ProfileAbsNet>("profile_abs", "cacc::models::ProfileAbsNet"),
      apps::train_net<models::ProfileArmNet>("profile_arm", "cacc::models::ProfileArmNet"),
      apps::train_net<models::ProfileArmDetrendNet>("profile_arm_detrend",
                                                    "cacc::models::ProfileArmDetrendNet")};
  return apps::train_main(
      argc, argv, nets,
      "cacc-train: train a network on spectrogram windows (thesis-format dataset or HDF5 "
      "tensors; --net profile reads each window's spectrum profile, --net profile_arm and "
      "profile_arm_detrend the whole "
      "arm's), with early stopping on a "
      "validation split by joint and time block");
}
