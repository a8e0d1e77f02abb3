// The operations (training, inference) of ProfileAbsNet, instantiated once.
#include "train_nets.hpp"

namespace cacc::apps {
template NetOps net_ops<models::ProfileAbsNet>();
} // namespace cacc::apps
