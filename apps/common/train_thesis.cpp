// run_training for ThesisNet, instantiated once.
#include "train_nets.hpp"

namespace cacc::apps {
template int run_training<models::ThesisNet>(const TrainArgs&, const TrainData&);
template Latency inference_latency<models::ThesisNet>(int);
template std::vector<float> predict_probabilities<models::ThesisNet>(const Weights&,
                                                                     const std::vector<float>&);
} // namespace cacc::apps
