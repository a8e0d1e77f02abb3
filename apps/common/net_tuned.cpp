// TunedNet, instantiated once for every app.
#include "cacc/layers/layers.hpp"
#include "cacc/models/thesis.hpp"
#include "registry.hpp"

namespace cacc::apps {
NetworkEntry tuned_net_entry() {
  using Net = models::TunedNet;
  return {"TunedNet", "cacc::models::TunedNet", Net::topology(),
          [](const Weights& w) -> std::unique_ptr<AnyNetwork> {
            return std::make_unique<NetworkModel<Net>>(w);
          }};
}
} // namespace cacc::apps
