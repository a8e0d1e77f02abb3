// ProfileNet and ProfileAbsNet, instantiated once for every app.
#include "cacc/layers/layers.hpp"
#include "cacc/models/profile.hpp"
#include "registry.hpp"

namespace cacc::apps {
NetworkEntry profile_net_entry() {
  using Net = models::ProfileNet;
  return {"ProfileNet", "cacc::models::ProfileNet", Net::topology(),
          [](const Weights& w) -> std::unique_ptr<AnyNetwork> {
            return std::make_unique<NetworkModel<Net>>(w);
          }};
}
NetworkEntry profile_abs_net_entry() {
  using Net = models::ProfileAbsNet;
  return {"ProfileAbsNet", "cacc::models::ProfileAbsNet", Net::topology(),
          [](const Weights& w) -> std::unique_ptr<AnyNetwork> {
            return std::make_unique<NetworkModel<Net>>(w);
          }};
}
} // namespace cacc::apps
