// run_training for ProfileAbsNet, instantiated once.
#include "train_nets.hpp"

namespace cacc::apps {
template int run_training<models::ProfileAbsNet>(const TrainArgs&, const TrainData&);
template Latency inference_latency<models::ProfileAbsNet>(int);
template std::vector<float> predict_probabilities<models::ProfileAbsNet>(const Weights&,
                                                                         const std::vector<float>&);
} // namespace cacc::apps
