#pragma once
/// \file
/// Optimisers with Keras' update rules and defaults: SGD (momentum, Nesterov), RMSprop, Adam
/// (Keras' epsilon-hat form; PyTorch's form as an option). The learning rate is a run-time value.
#include "cacc/core/error.hpp"
#include "cacc/train/trainer.hpp"

#include <cmath>
#include <string>
#include <vector>

namespace cacc::train {

enum class OptimiserKind { sgd, rmsprop, adam };

struct OptimiserConfig {
  OptimiserKind kind = OptimiserKind::adam;
  double learning_rate = 1e-3;
  double momentum = 0.0; ///< sgd
  bool nesterov = false; ///< sgd
  double rho = 0.9;      ///< rmsprop
  double beta1 = 0.9, beta2 = 0.999;
  double epsilon = 1e-7;
  bool torch_adam =
      false; ///< PyTorch's bias correction with epsilon outside, not Keras' epsilon-hat
  /// Decoupled weight decay on conv and dense kernels (Keras' `weight_decay`, AdamW):
  /// w -= lr * weight_decay * w before each update.
  double weight_decay = 0;

  /// Keras' defaults: SGD lr 0.01, RMSprop lr 0.001 rho 0.9, Adam lr 0.001 (0.9, 0.999), eps 1e-7.
  static OptimiserConfig keras(OptimiserKind k) {
    OptimiserConfig c;
    c.kind = k;
    c.learning_rate = k == OptimiserKind::sgd ? 0.01 : 0.001;
    return c;
  }
  static OptimiserKind parse(const std::string& name) {
    if (name == "adam") return OptimiserKind::adam;
    if (name == "sgd") return OptimiserKind::sgd;
    if (name == "rms" || name == "rmsprop") return OptimiserKind::rmsprop;
    throw Error("unknown optimiser '" + name + "' (adam, sgd, rms)");
  }
};

template <class T>
class Optimiser {
public:
  explicit Optimiser(OptimiserConfig c) : c_(c) {}
  const OptimiserConfig& config() const noexcept { return c_; }
  void set_learning_rate(double lr) noexcept { c_.learning_rate = lr; }
  long steps() const noexcept { return t_; }

  /// One update of every trained parameter from its gradient.
  void step(const std::vector<ParamRef<T>>& params) {
    if (m_.size() != params.size()) m_.assign(params.size(), {}), v_.assign(params.size(), {});
    ++t_;
    const double lr = c_.learning_rate;
    const double bc1 = 1 - std::pow(c_.beta1, double(t_)), bc2 = 1 - std::pow(c_.beta2, double(t_));
    for (std::size_t k = 0; k < params.size(); ++k) {
      if (!params[k].grad) continue;
      auto& p = *params[k].value;
      const auto& g = *params[k].grad;
      auto& m = m_[k];
      auto& v = v_[k];
      if (m.size() != p.size()) m.assign(p.size(), 0.0), v.assign(p.size(), 0.0);
      const double decay = params[k].kernel ? 1 - lr * c_.weight_decay : 1.0;
      for (std::size_t i = 0; i < p.size(); ++i) {
        const double gi = double(g[i]);
        double pi = double(p[i]) * decay;
        switch (c_.kind) {
        case OptimiserKind::sgd:
          if (c_.momentum > 0) {
            m[i] = c_.momentum * m[i] - lr * gi; // Keras' velocity
            pi += c_.nesterov ? c_.momentum * m[i] - lr * gi : m[i];
          } else {
            pi -= lr * gi;
          }
          break;
        case OptimiserKind::rmsprop:
          v[i] = c_.rho * v[i] + (1 - c_.rho) * gi * gi;
          pi -= lr * gi / (std::sqrt(v[i]) + c_.epsilon);
          break;
        case OptimiserKind::adam:
          m[i] = c_.beta1 * m[i] + (1 - c_.beta1) * gi;
          v[i] = c_.beta2 * v[i] + (1 - c_.beta2) * gi * gi;
          if (c_.torch_adam)
            pi -= lr * (m[i] / bc1) / (std::sqrt(v[i] / bc2) + c_.epsilon);
          else
            pi -= lr * std::sqrt(bc2) / bc1 * m[i] / (std::sqrt(v[i]) + c_.epsilon);
          break;
        }
        p[i] = T(pi);
      }
    }
  }

  /// State for checkpoints: step count and the first and second moments (or velocities).
  struct State {
    long t = 0;
    std::vector<std::vector<double>> m, v;
  };
  State state() const { return {t_, m_, v_}; }
  void set_state(State s) { t_ = s.t, m_ = std::move(s.m), v_ = std::move(s.v); }

private:
  OptimiserConfig c_;
  long t_ = 0;
  std::vector<std::vector<double>> m_, v_;
};

} // namespace cacc::train
