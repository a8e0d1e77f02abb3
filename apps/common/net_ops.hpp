#pragma once
// What of training depends on the network type, behind one small interface: the trainer of a
// compiled network (train::Trainer<Seq>) and its inference Network. Everything else of
// a run (data splits, cross-validation, logging, history CSV and PNG, the model and result files)
// (latency and probabilities included) is compiled once, in run_training(TrainArgs, TrainData,
// NetOps) and its neighbours of cacc_train_main. This header
// is all a translation unit that instantiates a network's training needs: no OpenCV, no JSON, no
// CLI, so that a cacc-tune candidate compiles only its network (docs/tuning.md).
#include "cacc/core/any_network.hpp"
#include "cacc/core/topology.hpp"
#include "cacc/train/fit_model.hpp"

#include <cstdint>
#include <memory>
#include <span>
#include <vector>

namespace cacc::apps {

struct TrainArgs;
struct TrainData;

struct Latency {
  double median_us = 0, p99_us = 0;
};

/// A network's trainer, its type erased.
class TrainerOps {
public:
  virtual ~TrainerOps() = default;
  virtual void init(train::Init how, std::uint64_t seed) = 0;
  virtual void set_batchnorm_momentum(double m) = 0;
  virtual void set_label_smoothing(double s) = 0;
  virtual void set_dropout(double rate) = 0;
  /// The trainer as train::fit and train::evaluate take it (compiled once, in train_run.cpp).
  virtual train::FitModel& model() = 0;
};

/// A network type as run_training sees it: everything of it that depends on the type.
struct NetOps {
  Topology topology;
  std::size_t outputs = 0;
  std::unique_ptr<TrainerOps> (*make)(int threads, std::uint64_t seed) = nullptr;
  /// its inference Network, batches split over `threads` threads
  std::unique_ptr<AnyNetwork> (*predictor)(const Weights&, int threads) = nullptr;
};

/// Trains (and cross-validates) the network `net` describes: compiled once (train_run.cpp).
int run_training(const TrainArgs& a, const TrainData& d, const NetOps& net);

/// The class probabilities of n samples (n x classes) under weights of the network type (an
/// ensemble's members: their mean; train_run.cpp), the batch split over `threads` threads.
std::vector<float> predict_probabilities(const NetOps& net, std::span<const Weights> members,
                                         const std::vector<float>& x, int threads = 1);

/// Batch-1 inference latency of the network type (its inference Network on this thread: median
/// and p99 of 200 forward passes after 30 warm-up ones; train_run.cpp).
Latency inference_latency(const NetOps& net);

template <class Seq>
class TrainerOf final : public TrainerOps {
public:
  TrainerOf(int threads, std::uint64_t seed) : t_(threads, seed), m_(t_) {}
  void init(train::Init how, std::uint64_t seed) override { t_.init(how, seed); }
  void set_batchnorm_momentum(double m) override { t_.set_batchnorm_momentum(m); }
  void set_label_smoothing(double s) override { t_.set_label_smoothing(s); }
  void set_dropout(double rate) override { t_.set_dropout(rate); }
  train::FitModel& model() override { return m_; }

private:
  train::Trainer<Seq, float> t_;
  train::FitModelOf<Seq> m_;
};

/// The operations of network type Seq: the one function a network's translation unit
/// instantiates (train_*.cpp, a cacc-tune candidate).
template <class Seq>
NetOps net_ops() {
  return {Seq::topology(), Seq::output_shape::size,
          [](int threads, std::uint64_t seed) -> std::unique_ptr<TrainerOps> {
            return std::make_unique<TrainerOf<Seq>>(threads, seed);
          },
          [](const Weights& w, int threads) -> std::unique_ptr<AnyNetwork> {
            return std::make_unique<NetworkModel<Seq>>(w, threads);
          }};
}

} // namespace cacc::apps
