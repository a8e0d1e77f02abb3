#pragma once
/// \file
/// What the training loop (fit.hpp) needs of a trainer, its network type erased: a batch forward
/// and backward, the parameters, the weights and the random source. The loop itself, its
/// checkpoints (HDF5) and its history do not depend on the network, so a program can compile
/// them once and instantiate only FitModelOf<Seq> per network (a cacc-tune candidate does:
/// cacc/jobs/net_ops.hpp).
#include "cacc/core/topology.hpp"
#include "cacc/train/trainer.hpp"

#include <cstdint>
#include <vector>

namespace cacc::train {

/// Samples in memory: n x (H x W x C) inputs and their labels.
struct Batch {
  const float* x = nullptr;
  const std::uint8_t* y = nullptr;
  std::size_t n = 0;
};

class FitModel {
public:
  virtual ~FitModel() = default;
  virtual Topology topology() const = 0;
  virtual std::size_t input_size() const = 0; ///< floats per sample
  virtual std::size_t classes() const = 0;
  /// Trainer::forward and Trainer::backward.
  virtual const float* forward(const float* x, int n, bool training, bool dropout = true) = 0;
  virtual double backward(const std::uint8_t* y, const std::vector<float>& class_weight,
                          bool loss_only) = 0;
  virtual std::vector<ParamRef<float>> parameters() = 0;
  virtual Weights weights() = 0;
  virtual void set_weights(const Weights& w) = 0;
  virtual Rng& rng() = 0;
  /// Trainer::set_batchnorm_averaging (precise BatchNorm).
  virtual bool set_batchnorm_averaging(bool on) = 0;
};

/// A Trainer seen as a FitModel (it refers to the trainer, which must outlive it).
template <class Seq>
class FitModelOf final : public FitModel {
public:
  explicit FitModelOf(Trainer<Seq, float>& t) : t_(t) {}
  Topology topology() const override { return Seq::topology(); }
  std::size_t input_size() const override { return Seq::input_shape::size; }
  std::size_t classes() const override { return Seq::output_shape::size; }
  const float* forward(const float* x, int n, bool training, bool dropout = true) override {
    return t_.forward(x, n, training, dropout);
  }
  double backward(const std::uint8_t* y, const std::vector<float>& class_weight,
                  bool loss_only) override {
    return t_.backward(y, class_weight, loss_only);
  }
  std::vector<ParamRef<float>> parameters() override { return t_.parameters(); }
  Weights weights() override { return t_.weights(); }
  void set_weights(const Weights& w) override { t_.set_weights(w); }
  Rng& rng() override { return t_.rng(); }
  bool set_batchnorm_averaging(bool on) override { return t_.set_batchnorm_averaging(on); }

private:
  Trainer<Seq, float>& t_;
};

} // namespace cacc::train
