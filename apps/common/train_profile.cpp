// The operations (training, inference) of ProfileNet, instantiated once.
#include "train_nets.hpp"

namespace cacc::apps {
template NetOps net_ops<models::ProfileNet>();
} // namespace cacc::apps
