// The operations (training, inference) of ThesisNet, instantiated once.
#include "train_nets.hpp"

namespace cacc::apps {
template NetOps net_ops<models::ThesisNet>();
} // namespace cacc::apps
