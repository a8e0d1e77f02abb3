#pragma once
/// \file
/// What of training depends on the network type, behind one small interface: the trainer of a
/// compiled network (train::Trainer<Seq>) and its inference Network. Everything else of a run
/// (data splits, cross-validation, ensembles, logging, the history, the model and result files,
/// latency and probabilities) is network-independent: jobs/train_run.hpp, compiled once in a
/// program (cacc's: in libcacc_train_main). This header is all a translation unit that
/// instantiates a network's training needs: no OpenCV, no JSON, no CLI, so that a cacc-tune
/// candidate compiles only its network (docs/tuning.md).
#include "cacc/core/any_network.hpp"
#include "cacc/core/topology.hpp"
#include "cacc/train/fit_model.hpp"

#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace cacc::jobs {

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
  /// The trainer as train::fit and train::evaluate take it.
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
/// instantiates (one per catalogue entry: train_nets.hpp; a cacc-tune candidate).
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

/// A network as a training program offers it.
struct TrainNet {
  std::string name, type; ///< a short name (cacc-train --net) and the C++ type
  NetOps (*ops)();        ///< net_ops<Net>, instantiated in the network's own translation unit
};

/// The network named `name` whose input is `shape` and whose outputs are `classes`: several
/// share a name, a family (profile_arm_detrend for 6 and 7 joints, two classes or three), and
/// the data picks the member. nullptr: none fits.
inline const TrainNet* family_member(std::span<const TrainNet> nets, std::string_view name,
                                     const DynShape& shape, std::size_t classes) {
  for (const auto& n : nets)
    if (n.name == name) {
      const NetOps o = n.ops();
      if (o.topology.input == shape && o.outputs == classes) return &n;
    }
  return nullptr;
}

/// The family's members for a message, by their C++ type as --help names them:
/// "cacc::models::ProfileArmDetrendNet (1x129x15 in, 3 out), ...".
inline std::string family_members(std::span<const TrainNet> nets, std::string_view name) {
  std::string s;
  for (const auto& n : nets)
    if (n.name == name) {
      const NetOps o = n.ops();
      s += (s.empty() ? "" : ", ") + n.type + " (" + o.topology.input.str() + " in, " +
           std::to_string(o.outputs) + " out)";
    }
  return s;
}

/// The entry of network type Net.
template <class Net>
TrainNet train_net(std::string name, std::string type) {
  return {std::move(name), std::move(type), &net_ops<Net>};
}

} // namespace cacc::jobs
