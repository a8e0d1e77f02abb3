#pragma once
/// \file
/// A compiled network behind a virtual interface, so programs that serve several topologies
/// (picked by the model file) instantiate each one once, in its own translation unit.
#include "cacc/core/network.hpp"
#include "cacc/core/topology.hpp"

#include <memory>
#include <span>
#include <string>

namespace cacc {

class AnyNetwork {
public:
  virtual ~AnyNetwork() = default;
  virtual const Topology& topology() const noexcept = 0;
  DynShape input_shape() const noexcept { return topology().input; }
  std::size_t output_size() const noexcept { return topology().output().size(); }
  /// As Network::forward_batch.
  virtual std::size_t forward_batch(std::span<const float> x, std::span<float> y) noexcept = 0;
};

template <class Seq, class Backend = DefaultBackend>
class NetworkModel final : public AnyNetwork {
public:
  explicit NetworkModel(const Weights& w)
      : topology_(Seq::topology()), net_(make_network<Seq, Backend>(w)) {}
  const Topology& topology() const noexcept override { return topology_; }
  std::size_t forward_batch(std::span<const float> x, std::span<float> y) noexcept override {
    return net_->forward_batch(x, y);
  }

private:
  Topology topology_;
  std::unique_ptr<Network<Seq, Backend>> net_;
};

} // namespace cacc
