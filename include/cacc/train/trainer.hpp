#pragma once
/// \file
/// Forward and backward passes of a whole Sequential over a mini-batch, for training. Parameters
/// live in Keras layout (the model file's), so weights move between training and the inference
/// Network unchanged. The loss is Keras' categorical cross-entropy on the Softmax output with
/// per-class weights: mean over the batch of w[y] * -log(clip(p[y], 1e-7, 1 - 1e-7)), with
/// Keras' label smoothing as an option.
#include "cacc/core/error.hpp"
#include "cacc/core/random.hpp"
#include "cacc/core/sequential.hpp"
#include "cacc/core/weights.hpp"
#include "cacc/train/layers/batchnorm.hpp"
#include "cacc/train/layers/conv2d.hpp"
#include "cacc/train/layers/dense.hpp"
#include "cacc/train/layers/simple.hpp"
#include "cacc/train/thread_pool.hpp"

#include <cmath>
#include <memory>
#include <tuple>
#include <vector>

namespace cacc::train {

/// How kernels start: the thesis's he_uniform for convs and hidden dense layers with Keras'
/// default glorot_uniform for the classifier, or one rule for all. Biases start at zero.
enum class Init { thesis, he_uniform, glorot_uniform };

template <class T>
struct ParamRef {
  Buffer<T>* value;
  Buffer<T>* grad; ///< null: not trained (BatchNorm's moving statistics)
  int layer;
  bool kernel = false; ///< a conv or dense kernel (what weight decay applies to)
};

template <class Seq, class T = float>
class Trainer {
public:
  static constexpr std::size_t depth = Seq::depth;
  static_assert(Seq::template layer<depth - 1>::info.softmax,
                "cacc: training needs a Softmax as the last layer (categorical cross-entropy)");
  static constexpr std::size_t in_size = Seq::input_shape::size, classes = Seq::output_shape::size;

  explicit Trainer(int threads = 1, std::uint64_t seed = 1)
      : pool_(threads), rng_(seed), seed_(seed), layers_(make(std::make_index_sequence<depth>{})) {
    init(Init::thesis, seed);
  }

  ThreadPool& pool() noexcept { return pool_; }
  /// Momentum of every BatchNorm's moving statistics (Keras: 0.99).
  void set_batchnorm_momentum(double m) {
    each([&](auto& l, std::size_t) {
      if constexpr (requires { l.momentum; }) l.momentum = T(m);
    });
  }
  /// Precise BatchNorm, step by step: on, every BatchNorm's moving statistics become the plain
  /// average of its batch statistics over the training passes that follow (run them with dropout
  /// off: the network inference runs), until it is turned off. False: the network has no
  /// BatchNorm.
  bool set_batchnorm_averaging(bool on) {
    bool any = false;
    each([&](auto& l, std::size_t) {
      if constexpr (requires { l.averaged; }) l.averaged = on ? 0 : -1, any = true;
    });
    return any;
  }
  /// Precise BatchNorm over the n samples x (n x H x W x C), batch_size at a time: full batches
  /// only, unless there is none (then one batch of n). Nothing else changes. False: no BatchNorm
  /// or no samples, nothing was run.
  bool estimate_batchnorm(const T* x, std::size_t n, int batch_size) {
    if (n == 0 || !set_batchnorm_averaging(true)) return false;
    const std::size_t b = std::size_t(std::max(batch_size, 1));
    const std::size_t batches = n >= b ? n / b : 1, size = n >= b ? b : n;
    for (std::size_t i = 0; i < batches; ++i)
      forward(x + i * size * in_size, int(size), true, false);
    set_batchnorm_averaging(false);
    return true;
  }
  /// One dropout rate for every Dropout layer (a tuning hyper-parameter); negative: each layer's
  /// own rate again.
  void set_dropout(double rate) {
    if (rate >= 1.0) throw Error("dropout rate must be below 1");
    each([&](auto& l, std::size_t) {
      if constexpr (requires { l.own_rate; }) l.rate = rate >= 0 ? rate : l.own_rate;
    });
  }
  /// Keras' label smoothing: targets (1 - s) one-hot + s / classes.
  void set_label_smoothing(double s) { smoothing_ = s; }

  /// Restarts the dropout mask sequence (for reproducible passes).
  void reseed(std::uint64_t seed) { rng_ = Rng(seed); }
  Rng& rng() noexcept { return rng_; }

  std::vector<ParamRef<T>> parameters() {
    std::vector<ParamRef<T>> out;
    const auto topo = Seq::topology();
    each([&](auto& l, std::size_t i) {
      auto p = l.params();
      auto g = l.grads();
      for (std::size_t k = 0; k < p.size(); ++k)
        out.push_back({p[k], g[k], int(i), topo.layers[i].params[k].name == "kernel"});
    });
    return out;
  }

  void init(Init how, std::uint64_t seed) {
    Rng r(seed);
    const auto topo = Seq::topology();
    std::size_t last_dense = 0;
    for (std::size_t i = 0; i < depth; ++i)
      if (topo.layers[i].kind == "dense") last_dense = i;
    each([&](auto& l, std::size_t i) {
      const auto& desc = topo.layers[i];
      auto ps = l.params();
      for (std::size_t k = 0; k < ps.size(); ++k) {
        const auto& spec = desc.params[k];
        auto& v = *ps[k];
        if (spec.name == "kernel") {
          // Keras: a conv's fans are receptive field x in / out channels; a dense kernel's are
          // its rows and columns. Both are count / out and count / in.
          const std::size_t out = spec.dims.back(), fan_in = spec.count() / out;
          const std::size_t fan_out = spec.count() / spec.dims[spec.dims.size() - 2];
          const bool glorot =
              how == Init::glorot_uniform || (how == Init::thesis && i == last_dense);
          const double limit =
              glorot ? std::sqrt(6.0 / double(fan_in + fan_out)) : std::sqrt(6.0 / double(fan_in));
          for (auto& x : v) x = T(r.uniform(-limit, limit));
        } else if (spec.name == "gamma" || spec.name == "moving_variance") {
          std::fill(v.begin(), v.end(), T(1));
        } else {
          std::fill(v.begin(), v.end(), T(0));
        }
      }
    });
  }

  Weights weights() {
    Weights w;
    w.layers.resize(depth);
    each([&](auto& l, std::size_t i) {
      for (auto* p : l.params()) w.layers[i].arrays.emplace_back(p->begin(), p->end());
      if constexpr (requires { l.epsilon; }) w.layers[i].epsilon = double(l.epsilon);
    });
    return w;
  }
  void set_weights(const Weights& w) {
    w.check(Seq::topology());
    each([&](auto& l, std::size_t i) {
      auto ps = l.params();
      for (std::size_t k = 0; k < ps.size(); ++k)
        ps[k]->assign(w.layers[i].arrays[k].begin(), w.layers[i].arrays[k].end());
      if constexpr (requires { l.epsilon; }) l.epsilon = T(w.layers[i].epsilon);
    });
  }

  /// Runs n samples (n x H x W x C); returns the n x classes probabilities (valid until the next
  /// forward). training: batch statistics and dropout; dropout=false turns dropout off.
  const T* forward(const T* x, int n, bool training, bool dropout = true) {
    if (n < 1) throw Error("empty batch");
    n_ = n;
    pass_ = Pass{n, &pool_, &rng_, training, dropout};
    acts_[0].assign(x, x + std::size_t(n) * in_size);
    run_forward(std::make_index_sequence<depth>{});
    return acts_[depth].data();
  }

  /// The output of layer i - 1 of the last forward pass (0: the input), n x its shape.
  const Buffer<T>& activation(std::size_t i) const { return acts_[i]; }

  /// The loss of the last forward pass against labels y, and (unless loss_only) its gradients,
  /// accumulated into the parameters' grad arrays after zeroing them.
  double backward(const std::uint8_t* y, const std::vector<T>& class_weight = {},
                  bool loss_only = false) {
    const int n = n_;
    const T* p = acts_[depth].data();
    Buffer<T>& d = dbuf_[depth % 2];
    d.assign(std::size_t(n) * classes, T(0));
    double loss = 0;
    constexpr double eps = 1e-7;
    for (int s = 0; s < n; ++s) {
      if (y[s] >= classes)
        throw Error("label " + std::to_string(y[s]) + " is not a class of the network");
      const double w = class_weight.empty() ? 1.0 : double(class_weight[y[s]]);
      for (std::size_t k = 0; k < classes; ++k) {
        const double target = (k == y[s] ? 1.0 - smoothing_ : 0.0) + smoothing_ / double(classes);
        if (target == 0) continue;
        const double q = double(p[std::size_t(s) * classes + k]);
        loss += -w * target * std::log(std::clamp(q, eps, 1.0 - eps)) / n;
        if (q > eps && q < 1.0 - eps) d[std::size_t(s) * classes + k] = T(-w * target / (q * n));
      }
    }
    if (loss_only) return loss;
    for (auto& pr : parameters())
      if (pr.grad) std::fill(pr.grad->begin(), pr.grad->end(), T(0));
    run_backward(std::make_index_sequence<depth>{});
    return loss;
  }

  /// The input gradient of the last backward pass (n x H x W x C).
  const Buffer<T>& input_grad() const { return dbuf_[0]; }

private:
  template <std::size_t I>
  using L = Trainable<typename Seq::template layer<I>, T>;
  template <std::size_t... Is>
  static auto make(std::index_sequence<Is...>) {
    return std::tuple<L<Is>...>(L<Is>(Seq::dims[Is], Seq::dims[Is + 1])...);
  }
  template <class F>
  void each(F&& f) {
    [&]<std::size_t... Is>(std::index_sequence<Is...>) { (f(std::get<Is>(layers_), Is), ...); }
    (std::make_index_sequence<depth>{});
  }
  template <std::size_t... Is>
  void run_forward(std::index_sequence<Is...>) {
    ((acts_[Is + 1].resize(std::size_t(n_) * Seq::dims[Is + 1].size()),
      std::get<Is>(layers_).forward(acts_[Is].data(), acts_[Is + 1].data(), pass_)),
     ...);
  }
  template <std::size_t I>
  void backward_one() {
    // dbuf_[(I + 1) % 2] holds d loss / d output of layer I; write d / d input to dbuf_[I % 2].
    Buffer<T>& dy = dbuf_[(I + 1) % 2];
    Buffer<T>& dx = dbuf_[I % 2];
    dx.resize(std::size_t(n_) * Seq::dims[I].size());
    std::get<I>(layers_).backward(acts_[I].data(), acts_[I + 1].data(), dy.data(), dx.data(),
                                  pass_);
  }
  template <std::size_t... Is>
  void run_backward(std::index_sequence<Is...>) {
    (backward_one<depth - 1 - Is>(), ...);
  }

  ThreadPool pool_;
  Rng rng_;
  std::uint64_t seed_;
  decltype(make(std::make_index_sequence<depth>{})) layers_;
  std::array<Buffer<T>, depth + 1> acts_;
  std::array<Buffer<T>, 2> dbuf_;
  Pass pass_;
  int n_ = 0;
  double smoothing_ = 0;
};

} // namespace cacc::train
