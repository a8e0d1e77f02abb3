// run_training for ProfileNet, instantiated once.
#include "train_nets.hpp"

namespace cacc::apps {
template int run_training<models::ProfileNet>(const TrainArgs&, const TrainData&);
template Latency inference_latency<models::ProfileNet>(int);
template std::vector<float> predict_probabilities<models::ProfileNet>(const Weights&,
                                                                      const std::vector<float>&);
} // namespace cacc::apps
