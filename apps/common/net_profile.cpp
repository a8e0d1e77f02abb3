// ProfileNet, ProfileAbsNet, ProfileArmNet and ProfileArmDetrendNet, instantiated once for every
// app.
#include "cacc/layers/layers.hpp"
#include "cacc/models/profile.hpp"
#include "registry.hpp"

namespace cacc::apps {
NetworkEntry profile_net_entry() {
  return network_entry<models::ProfileNet>("ProfileNet", "cacc::models::ProfileNet");
}
NetworkEntry profile_abs_net_entry() {
  return network_entry<models::ProfileAbsNet>("ProfileAbsNet", "cacc::models::ProfileAbsNet");
}
NetworkEntry profile_arm_net_entry() {
  return network_entry<models::ProfileArmNet>("ProfileArmNet", "cacc::models::ProfileArmNet");
}
NetworkEntry profile_arm_detrend_net_entry() {
  return network_entry<models::ProfileArmDetrendNet>("ProfileArmDetrendNet",
                                                     "cacc::models::ProfileArmDetrendNet");
}
} // namespace cacc::apps
