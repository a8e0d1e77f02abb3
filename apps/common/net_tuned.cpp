// TunedNet, instantiated once for every app.
#include "cacc/layers/layers.hpp"
#include "cacc/models/thesis.hpp"
#include "registry.hpp"

namespace cacc::apps {
NetworkEntry tuned_net_entry() {
  return network_entry<models::TunedNet>("TunedNet", "cacc::models::TunedNet");
}
} // namespace cacc::apps
