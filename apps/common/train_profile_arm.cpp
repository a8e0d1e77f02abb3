// The operations (training, inference) of ProfileArmNet, instantiated once.
#include "train_nets.hpp"

namespace cacc::apps {
template NetOps net_ops<models::ProfileArmNet>();
} // namespace cacc::apps
