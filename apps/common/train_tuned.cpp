// run_training for TunedNet, instantiated once.
#include "train_nets.hpp"

namespace cacc::apps {
template int run_training<models::TunedNet>(const TrainArgs&, const TrainData&);
template Latency inference_latency<models::TunedNet>(int);
template std::vector<float> predict_probabilities<models::TunedNet>(const Weights&,
                                                                    const std::vector<float>&);
} // namespace cacc::apps
