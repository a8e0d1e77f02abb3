// run_training for ProfileArmNet, instantiated once.
#include "train_nets.hpp"

namespace cacc::apps {
template int run_training<models::ProfileArmNet>(const TrainArgs&, const TrainData&);
template Latency inference_latency<models::ProfileArmNet>(int);
template std::vector<float> predict_probabilities<models::ProfileArmNet>(const Weights&,
                                                                         const std::vector<float>&);
} // namespace cacc::apps
