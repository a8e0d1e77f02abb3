#pragma once
/// \file
/// A compiled network behind a virtual interface, so programs that serve several topologies
/// (picked by the model file) instantiate each one once, in its own translation unit.
#include "cacc/core/error.hpp"
#include "cacc/core/network.hpp"
#include "cacc/core/topology.hpp"
#include "cacc/core/worker_pool.hpp"

#include <algorithm>
#include <memory>
#include <span>
#include <string>
#include <vector>

namespace cacc {

class AnyNetwork {
public:
  virtual ~AnyNetwork() = default;
  virtual const Topology& topology() const noexcept = 0;
  DynShape input_shape() const noexcept { return topology().input; }
  std::size_t output_size() const noexcept { return topology().output().size(); }
  /// As Network::forward_batch (the samples split over the model's threads).
  virtual std::size_t forward_batch(std::span<const float> x, std::span<float> y) noexcept = 0;
  virtual int threads() const noexcept = 0;
};

/// Network<Seq> behind AnyNetwork. With threads > 1 it holds one Network per thread (each has its
/// activations inline) and forward_batch gives each a contiguous share of the samples: the outputs
/// are those of one thread, bit for bit, and a call allocates nothing and takes no lock.
template <class Seq, class Backend = DefaultBackend>
class NetworkModel final : public AnyNetwork {
public:
  explicit NetworkModel(const Weights& w, int threads = 1) : topology_(Seq::topology()) {
    const int n = threads < 1 ? 1 : threads;
    for (int t = 0; t < n; ++t) nets_.push_back(make_network<Seq, Backend>(w));
    if (n > 1) pool_ = std::make_unique<WorkerPool>(n);
  }
  const Topology& topology() const noexcept override { return topology_; }
  int threads() const noexcept override { return int(nets_.size()); }
  std::size_t forward_batch(std::span<const float> x, std::span<float> y) noexcept override {
    using N = Network<Seq, Backend>;
    const std::size_t n = std::min(x.size() / N::input_size, y.size() / N::output_size);
    if (!pool_ || n < 2) return nets_[0]->forward_batch(x.first(n * N::input_size), y);
    struct Job {
      NetworkModel* self;
      const float* x;
      float* y;
      std::size_t n;
    } job{this, x.data(), y.data(), n};
    pool_->run(
        [](void* ctx, int t) noexcept {
          const auto& j = *static_cast<const Job*>(ctx);
          const std::size_t k = j.self->nets_.size(), b = j.n * std::size_t(t) / k,
                            e = j.n * std::size_t(t + 1) / k;
          j.self->nets_[std::size_t(t)]->forward_batch(
              std::span<const float>(j.x + b * N::input_size, (e - b) * N::input_size),
              std::span<float>(j.y + b * N::output_size, (e - b) * N::output_size));
        },
        &job);
    return n;
  }

private:
  Topology topology_;
  std::vector<std::unique_ptr<Network<Seq, Backend>>> nets_;
  std::unique_ptr<WorkerPool> pool_;
};

/// Several networks of one topology behind AnyNetwork: an ensemble whose output is the mean of its
/// members' outputs (their class probabilities). The first member writes y, the others go through
/// a scratch block of `chunk` samples allocated at construction, so a call allocates nothing.
class EnsembleNetwork final : public AnyNetwork {
public:
  static constexpr std::size_t chunk = 64;

  explicit EnsembleNetwork(std::vector<std::unique_ptr<AnyNetwork>> members)
      : members_(std::move(members)) {
    if (members_.empty()) throw Error("an ensemble needs at least one network");
    for (const auto& m : members_)
      if (m->topology().str() != members_[0]->topology().str())
        throw Error("an ensemble's networks must share one topology");
    scratch_.resize(chunk * members_[0]->output_size());
  }
  const Topology& topology() const noexcept override { return members_[0]->topology(); }
  int threads() const noexcept override { return members_[0]->threads(); }
  std::size_t members() const noexcept { return members_.size(); }

  std::size_t forward_batch(std::span<const float> x, std::span<float> y) noexcept override {
    const std::size_t in = input_shape().size(), out = output_size();
    const std::size_t n = members_[0]->forward_batch(x, y);
    for (std::size_t m = 1; m < members_.size(); ++m)
      for (std::size_t b = 0; b < n; b += chunk) {
        const std::size_t k = std::min(chunk, n - b);
        members_[m]->forward_batch(x.subspan(b * in, k * in), std::span<float>(scratch_));
        for (std::size_t i = 0; i < k * out; ++i) y[b * out + i] += scratch_[i];
      }
    const float inv = 1.0f / float(members_.size());
    if (members_.size() > 1)
      for (std::size_t i = 0; i < n * out; ++i) y[i] *= inv;
    return n;
  }

private:
  std::vector<std::unique_ptr<AnyNetwork>> members_;
  std::vector<float> scratch_;
};

/// The network of a model's members: `make(weights)` for one, their EnsembleNetwork for several.
template <class Make>
std::unique_ptr<AnyNetwork> make_ensemble(std::span<const Weights> members, Make&& make) {
  if (members.empty()) throw Error("an ensemble needs at least one network");
  if (members.size() == 1) return make(members[0]);
  std::vector<std::unique_ptr<AnyNetwork>> nets;
  for (const auto& w : members) nets.push_back(make(w));
  return std::make_unique<EnsembleNetwork>(std::move(nets));
}

} // namespace cacc
