// ThesisNet, instantiated once for every app.
#include "cacc/layers/layers.hpp"
#include "cacc/models/thesis.hpp"
#include "registry.hpp"

namespace cacc::apps {
NetworkEntry thesis_net_entry() {
  return network_entry<models::ThesisNet>("ThesisNet", "cacc::models::ThesisNet");
}
} // namespace cacc::apps
