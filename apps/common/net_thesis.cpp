// ThesisNet, instantiated once for every app.
#include "cacc/layers/layers.hpp"
#include "cacc/models/thesis.hpp"
#include "registry.hpp"

namespace cacc::apps {
NetworkEntry thesis_net_entry() {
  using Net = models::ThesisNet;
  return {"ThesisNet", "cacc::models::ThesisNet", Net::topology(),
          [](const Weights& w) -> std::unique_ptr<AnyNetwork> {
            return std::make_unique<NetworkModel<Net>>(w);
          }};
}
} // namespace cacc::apps
