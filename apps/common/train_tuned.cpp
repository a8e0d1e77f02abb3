// The operations (training, inference) of TunedNet, instantiated once.
#include "train_nets.hpp"

namespace cacc::apps {
template NetOps net_ops<models::TunedNet>();
} // namespace cacc::apps
