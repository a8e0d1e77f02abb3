#pragma once
// What of training depends on the network type, behind one small interface: the trainer of a
// compiled network (train::Trainer<Seq>), inference latency and probabilities. Everything else of
// a run (data splits, cross-validation, logging, history CSV and PNG, the model and result files)
// is compiled once, in run_training(TrainArgs, TrainData, NetOps) of cacc_train_main. This header
// is all a translation unit that instantiates a network's training needs: no OpenCV, no JSON, no
// CLI, so that a cacc-tune candidate compiles only its network (docs/tuning.md).
#include "cacc/core/network.hpp"
#include "cacc/core/random.hpp"
#include "cacc/core/topology.hpp"
#include "cacc/train/fit_model.hpp"

#include <algorithm>
#include <chrono>
#include <cstdint>
#include <memory>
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

/// A network type as run_training sees it.
struct NetOps {
  Topology topology;
  std::size_t outputs = 0;
  std::unique_ptr<TrainerOps> (*make)(int threads, std::uint64_t seed) = nullptr;
};

/// Trains (and cross-validates) the network `net` describes: compiled once (train_run.cpp).
int run_training(const TrainArgs& a, const TrainData& d, const NetOps& net);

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

template <class Seq>
NetOps net_ops() {
  return {Seq::topology(), Seq::output_shape::size,
          [](int threads, std::uint64_t seed) -> std::unique_ptr<TrainerOps> {
            return std::make_unique<TrainerOf<Seq>>(threads, seed);
          }};
}

/// Trains (and cross-validates with --kfold) one network type; instantiated per network.
template <class Seq>
int run_training(const TrainArgs& a, const TrainData& d) {
  return run_training(a, d, net_ops<Seq>());
}

/// The class probabilities of n samples (n x classes) under a model of the network type.
template <class Seq>
std::vector<float> predict_probabilities(const Weights& w, const std::vector<float>& x) {
  constexpr std::size_t in = Seq::input_shape::size, out = Seq::output_shape::size;
  if (x.size() % in) throw Error("predict: the samples are not of the network's input size");
  auto net = make_network<Seq>(w);
  std::vector<float> p(x.size() / in * out);
  for (std::size_t i = 0; i < x.size() / in; ++i)
    net->forward(std::span<const float, in>(x.data() + i * in, in),
                 std::span<float, out>(p.data() + i * out, out));
  return p;
}

/// Batch-1 inference latency of the network type (inference Network, this thread).
template <class Seq>
Latency inference_latency(int) {
  train::Trainer<Seq, float> t(1, 1); // he_uniform weights: the time does not depend on them
  auto net = make_network<Seq>(t.weights());
  std::vector<float> x(Seq::input_shape::size), y(Seq::output_shape::size);
  Rng r(3);
  for (auto& v : x) v = float(r.uniform());
  using clock = std::chrono::steady_clock;
  std::vector<double> us;
  for (int i = 0; i < 230; ++i) {
    const auto t0 = clock::now();
    net->forward(std::span<const float, Seq::input_shape::size>(x.data(), x.size()),
                 std::span<float, Seq::output_shape::size>(y.data(), y.size()));
    const double dt = std::chrono::duration<double, std::micro>(clock::now() - t0).count();
    if (i >= 30) us.push_back(dt); // warm-up
  }
  std::sort(us.begin(), us.end());
  return {us[us.size() / 2], us[std::min(us.size() - 1, us.size() * 99 / 100)]};
}

} // namespace cacc::apps
