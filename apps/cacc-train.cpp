// cacc-train: train a compiled network on a dataset (thesis format or HDF5 tensors).
//   cacc-train --dataset DIR --model OUT.h5 [--inner-optimiser adam|sgd|rms] [--kfold 5] ...
#include "cacc/models/profile.hpp"
#include "cacc/models/thesis.hpp"
#include "common/train_main.hpp"

using namespace cacc;

int main(int argc, char** argv) {
  const apps::TrainNet nets[] = {
      {"thesis", "cacc::models::ThesisNet", &models::ThesisNet::topology,
       &apps::run_training<models::ThesisNet>, &apps::inference_latency<models::ThesisNet>,
       &apps::predict_probabilities<models::ThesisNet>},
      {"tuned", "cacc::models::TunedNet", &models::TunedNet::topology,
       &apps::run_training<models::TunedNet>, &apps::inference_latency<models::TunedNet>,
       &apps::predict_probabilities<models::TunedNet>},
      {"profile", "cacc::models::ProfileNet", &models::ProfileNet::topology,
       &apps::run_training<models::ProfileNet>, &apps::inference_latency<models::ProfileNet>,
       &apps::predict_probabilities<models::ProfileNet>},
      {"profile_abs", "cacc::models::ProfileAbsNet", &models::ProfileAbsNet::topology,
       &apps::run_training<models::ProfileAbsNet>, &apps::inference_latency<models::ProfileAbsNet>,
       &apps::predict_probabilities<models::ProfileAbsNet>}};
  return apps::train_main(
      argc, argv, nets,
      "cacc-train: train a network on spectrogram windows (thesis-format dataset or HDF5 "
      "tensors; --net profile reads each window's spectrum profile), with early stopping on a "
      "validation split by joint and time block");
}
