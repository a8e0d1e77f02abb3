// The operations (training, inference) of ProfileArmDetrendNet, instantiated once.
#include "train_nets.hpp"

namespace cacc::apps {
template NetOps net_ops<models::ProfileArmDetrendNet>();
} // namespace cacc::apps
