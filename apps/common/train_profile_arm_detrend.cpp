// run_training for ProfileArmDetrendNet, instantiated once.
#include "train_nets.hpp"

namespace cacc::apps {
template int run_training<models::ProfileArmDetrendNet>(const TrainArgs&, const TrainData&);
template Latency inference_latency<models::ProfileArmDetrendNet>(int);
template std::vector<float>
predict_probabilities<models::ProfileArmDetrendNet>(const Weights&, const std::vector<float>&);
} // namespace cacc::apps
