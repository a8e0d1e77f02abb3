#pragma once
/// \file
/// The training loop: shuffled mini-batches, class weights, validation after every epoch, early
/// stopping on loss / val_loss / val_accuracy with the best weights restored, a checkpoint after
/// every epoch (written atomically) and resuming from one. After every epoch, before the network
/// is validated or kept, its BatchNorm statistics are re-estimated on training samples (precise
/// BatchNorm, FitOptions::precise_batchnorm; 0: Keras' moving averages as they are). The loop runs
/// on a FitModel (fit_model.hpp): compiled once for every network; fit(Trainer&, ...) wraps it.
#include "cacc/core/error.hpp"
#include "cacc/core/fingerprint.hpp"
#include "cacc/io/hdf5.hpp"
#include "cacc/io/model_file.hpp"
#include "cacc/train/fit_model.hpp"
#include "cacc/train/metrics.hpp"
#include "cacc/train/optimiser.hpp"
#include "cacc/train/trainer.hpp"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <functional>
#include <limits>
#include <map>
#include <numeric>
#include <sstream>
#include <string>
#include <vector>

namespace cacc::train {

struct EpochLog {
  int epoch = 0; ///< 1-based
  double loss = 0, accuracy = 0, val_loss = NAN, val_accuracy = NAN, seconds = 0, learning_rate = 0;
  /// Each class's recall on the validation samples (NaN for a class with none); empty without
  /// validation (and for the epochs of a resumed run before its checkpoint).
  std::vector<double> val_recall;
};

struct FitOptions {
  int epochs = 200;
  int batch_size = 32;
  std::string monitor = "loss"; ///< loss | val_loss | val_accuracy
  int patience = 3;             ///< epochs without improvement before stopping (0: never stop)
  bool restore_best = true;
  std::vector<float> class_weight; ///< empty: all 1
  std::string checkpoint;          ///< file written after every epoch; empty: none
  bool resume = false;             ///< continue from `checkpoint`
  /// What else a checkpoint belongs to (e.g. "seed=3 net=ThesisNet"): written into it, and a
  /// resume refuses a checkpoint that says otherwise. The data, the batch size, the monitor and
  /// the weight averaging are always compared.
  std::string run;
  /// Keras' `use_ema`: validate, keep and return an exponential moving average of the trained
  /// weights with this momentum (0: off; Keras' default when on is 0.99). BatchNorm's
  /// statistics are the live network's, re-estimated on the average (precise_batchnorm) or, with
  /// precise_batchnorm 0, taken as they are.
  double ema = 0;
  /// The average's warm-up (TensorFlow's ExponentialMovingAverage with num_updates): step t
  /// averages with min(ema, (1 + t) / (10 + t)), so that after a short run the average is of the
  /// weights trained, not still half their initialisation (0.99 over 70 steps keeps 50 % of it).
  bool ema_warmup = false;
  /// Precise BatchNorm: after every epoch, before validation and before the weights are kept,
  /// every BatchNorm's statistics are re-estimated as the average batch statistics of this many
  /// training samples (the first of the epoch's shuffled order, not augmented, dropout off, in
  /// full batches; all of them when there are fewer), on the weights being validated (the
  /// average with `ema`). Momentum averages lag the weights by about 1 / (1 - momentum) steps:
  /// after a short run they still hold mostly their starting values, so validation would score
  /// another network than the one trained (docs/tuning.md). 0: Keras' moving statistics.
  std::size_t precise_batchnorm = 1024;
  /// Transforms a training batch in place before each step (augmentation); may be empty.
  std::function<void(float* x, std::size_t n, Rng& rng)> augment;
  std::function<void(int epoch, std::size_t done, std::size_t total, double loss, double acc)>
      on_batch;
  std::function<void(const EpochLog&)> on_epoch;
};

struct History {
  std::vector<EpochLog> epochs;
  int best_epoch = 0;
  bool stopped_early = false;
};

/// Keras' weights: max count / class count (classes without samples get 0).
inline std::vector<float> balanced_class_weights(const std::uint8_t* y, std::size_t n,
                                                 std::size_t classes) {
  std::vector<std::size_t> c(classes, 0);
  for (std::size_t i = 0; i < n; ++i) ++c[y[i]];
  const double mx = double(*std::max_element(c.begin(), c.end()));
  std::vector<float> w(classes);
  for (std::size_t k = 0; k < classes; ++k) w[k] = c[k] ? float(mx / double(c[k])) : 0.0f;
  return w;
}

/// Loss (class-weighted as in training, or unweighted) and predictions on a dataset, in
/// evaluation mode (moving statistics, no dropout), batch_size samples at a time: the trainer's
/// activations grow to that batch, so validation passes the training batch size and a trial's
/// memory stays that of training (docs/tuning.md, "Memory per shape").
inline double evaluate(FitModel& t, const Batch& data, std::vector<std::uint8_t>& pred,
                       int batch_size = 32, const std::vector<float>& class_weight = {}) {
  const std::size_t in = t.input_size(), k = t.classes();
  pred.resize(data.n);
  double loss = 0;
  for (std::size_t s = 0; s < data.n; s += std::size_t(batch_size)) {
    const int n = int(std::min<std::size_t>(std::size_t(batch_size), data.n - s));
    const float* p = t.forward(data.x + s * in, n, false);
    for (int i = 0; i < n; ++i)
      pred[s + std::size_t(i)] =
          std::uint8_t(std::max_element(p + std::size_t(i) * k, p + std::size_t(i + 1) * k) -
                       (p + std::size_t(i) * k));
    loss += t.backward(data.y + s, class_weight, true) * n;
  }
  return data.n ? loss / double(data.n) : 0.0;
}

/// Class probabilities (n x classes) on a dataset in evaluation mode, batch_size samples at a time
/// (an ensemble averages its members' from here).
inline std::vector<float> probabilities(FitModel& t, const Batch& data, int batch_size = 32) {
  const std::size_t in = t.input_size(), k = t.classes();
  std::vector<float> out(data.n * k);
  for (std::size_t s = 0; s < data.n; s += std::size_t(batch_size)) {
    const int n = int(std::min<std::size_t>(std::size_t(batch_size), data.n - s));
    const float* p = t.forward(data.x + s * in, n, false);
    std::copy(p, p + std::size_t(n) * k, out.begin() + std::ptrdiff_t(s * k));
  }
  return out;
}

namespace detail {
/// What a checkpoint must match to be resumed: the run's description and a fingerprint of its
/// training and validation data (FNV-1a over the samples' bytes and labels).
inline std::string run_identity(const FitOptions& o, std::size_t sample_size, const Batch& train,
                                const Batch* val) {
  Fnv1a h;
  auto mix = [&](const void* p, std::size_t n) { h.add_bytes(p, n); };
  for (const Batch* d : {&train, val}) {
    if (!d) continue;
    mix(&d->n, sizeof d->n);
    mix(d->x, d->n * sample_size * sizeof(float));
    mix(d->y, d->n);
  }
  std::string s = "data=" + h.hex() + " samples=" + std::to_string(train.n) +
                  " batch_size=" + std::to_string(o.batch_size) + " monitor=" + o.monitor +
                  " ema=" + std::to_string(o.ema) + (o.ema_warmup ? " ema_warmup=1" : "") +
                  " precise_batchnorm=" + std::to_string(o.precise_batchnorm);
  if (!o.run.empty()) s += " " + o.run;
  return s;
}

/// The first `key=value` word of `a` that `b` says differently, as "key X there, Y here".
inline std::string first_difference(const std::string& there, const std::string& here) {
  auto words = [](const std::string& s) {
    std::map<std::string, std::string> m;
    std::istringstream is(s);
    for (std::string w; is >> w;) {
      const auto eq = w.find('=');
      m[w.substr(0, eq)] = eq == std::string::npos ? "" : w.substr(eq + 1);
    }
    return m;
  };
  const auto a = words(there), b = words(here);
  for (const auto& [k, v] : b) {
    const auto it = a.find(k);
    if (it == a.end()) return k + " missing there, " + v + " here";
    if (it->second != v) return k + " " + it->second + " there, " + v + " here";
  }
  for (const auto& [k, v] : a)
    if (!b.count(k)) return k + " " + v + " there, missing here";
  return "";
}

inline void save_checkpoint(const std::string& path, const Topology& topo, const Weights& w,
                            const Weights& best, const Weights* ema,
                            const Optimiser<float>::State& opt,
                            const std::array<std::uint64_t, 4>& rng, const History& h, int wait,
                            double best_value, const std::string& run) {
  io::write_atomically(path, [&](const std::string& tmp) {
    h5::File f = h5::File::create(tmp);
    io::write_layers(f.id(), "weights", topo, w, path);
    io::write_layers(f.id(), "best", topo, best, path);
    if (ema) io::write_layers(f.id(), "ema", topo, *ema, path);
    const hid_t r = f.id();
    h5::write_string_attr(r, "format", "cacc-checkpoint", path);
    h5::write_string_attr(r, "topology", topo.str(), path);
    h5::write_string_attr(r, "run", run, path);
    h5::write_numeric_attrs<std::int64_t>(r, "optimiser_steps", {std::int64_t(opt.t)}, true, path);
    h5::write_numeric_attrs<std::int64_t>(r, "wait", {wait}, true, path);
    h5::write_numeric_attrs<std::int64_t>(r, "best_epoch", {h.best_epoch}, true, path);
    h5::write_numeric_attrs<double>(r, "best_value", {best_value}, true, path);
    std::vector<std::int64_t> rs(rng.begin(), rng.end());
    h5::write_numeric_attrs<std::int64_t>(r, "rng", rs, false, path);
    for (std::size_t k = 0; k < opt.m.size(); ++k) {
      if (opt.m[k].empty()) continue;
      h5::write_array<double>(r, "optimiser/m" + std::to_string(k), {opt.m[k].size()},
                              opt.m[k].data(), path);
      h5::write_array<double>(r, "optimiser/v" + std::to_string(k), {opt.v[k].size()},
                              opt.v[k].data(), path);
    }
    std::vector<double> hist;
    for (const auto& e : h.epochs)
      hist.insert(hist.end(), {double(e.epoch), e.loss, e.accuracy, e.val_loss, e.val_accuracy,
                               e.seconds, e.learning_rate});
    if (!hist.empty())
      h5::write_array<double>(r, "history", {h.epochs.size(), 7}, hist.data(), path);
    f.close();
  });
}

inline Weights read_layers(const h5::File& f, const std::string& group, const Topology& topo) {
  Weights w;
  w.layers.resize(topo.layers.size());
  for (std::size_t i = 0; i < topo.layers.size(); ++i) {
    const std::string g = group + "/" + topo.group_name(i);
    for (const auto& spec : topo.layers[i].params)
      w.layers[i].arrays.push_back(
          h5::read_array<float>(f.id(), g + "/" + spec.name, f.path()).data);
    if (topo.layers[i].kind == "batchnorm") {
      h5::Handle gh = h5::open_group(f.id(), g, f.path());
      w.layers[i].epsilon = h5::read_numeric_attrs<double>(gh.get(), "epsilon", f.path())[0];
    }
  }
  w.check(topo);
  return w;
}
/// Precise BatchNorm over train's samples order[0, n), batch_size at a time in full batches
/// (one batch of n when there is none), gathered into buf (batch_size samples).
inline void estimate_batchnorm(FitModel& t, const Batch& train,
                               const std::vector<std::size_t>& order, std::size_t n, int batch_size,
                               Buffer<float>& buf) {
  const std::size_t in = t.input_size(), b = std::size_t(std::max(batch_size, 1));
  const std::size_t batches = n >= b ? n / b : 1, size = n >= b ? b : n;
  if (n == 0 || !t.set_batchnorm_averaging(true)) return;
  for (std::size_t k = 0; k < batches; ++k) {
    for (std::size_t i = 0; i < size; ++i)
      std::copy_n(train.x + order[k * size + i] * in, in, buf.data() + i * in);
    t.forward(buf.data(), int(size), true, false);
  }
  t.set_batchnorm_averaging(false);
}
} // namespace detail

inline History fit(FitModel& t, Optimiser<float>& opt, const Batch& train, const Batch* val,
                   const FitOptions& o) {
  const std::size_t in = t.input_size(), classes = t.classes();
  if (train.n == 0) throw Error("no training samples");
  if (o.monitor != "loss" && o.monitor != "val_loss" && o.monitor != "val_accuracy")
    throw Error("unknown monitor '" + o.monitor + "' (loss, val_loss, val_accuracy)");
  if (o.monitor != "loss" && (!val || val->n == 0))
    throw Error("monitoring " + o.monitor + " needs a validation set");
  const bool maximise = o.monitor == "val_accuracy";
  const auto topo = t.topology();
  History h;
  int wait = 0;
  double best =
      maximise ? -std::numeric_limits<double>::infinity() : std::numeric_limits<double>::infinity();
  Weights best_w = t.weights();
  auto params = t.parameters();
  Rng& rng = t.rng();
  // The moving average, as a whole set of weights (moving statistics copied from the live ones).
  Weights ema = t.weights();
  std::vector<std::pair<std::size_t, std::size_t>> where; // params[k] -> ema.layers[i].arrays[j]
  for (std::size_t i = 0, k = 0; i < ema.layers.size(); ++i)
    for (std::size_t j = 0; j < ema.layers[i].arrays.size(); ++j, ++k) where.push_back({i, j});
  auto update_ema = [&] {
    const double t = double(opt.steps()); // after this step: 1, 2, ...
    const float m = float(o.ema_warmup ? std::min(o.ema, (1 + t) / (10 + t)) : o.ema);
    for (std::size_t k = 0; k < params.size(); ++k) {
      auto& a = ema.layers[where[k].first].arrays[where[k].second];
      const auto& p = *params[k].value;
      if (!params[k].grad) {
        std::copy(p.begin(), p.end(), a.begin());
        continue;
      }
      for (std::size_t i = 0; i < a.size(); ++i) a[i] = m * a[i] + (1 - m) * p[i];
    }
  };
  // Validation and the kept weights see the average when there is one.
  auto model_weights = [&] { return o.ema > 0 ? ema : t.weights(); };

  // Only a checkpoint needs it (a pass over all the data).
  const std::string run = o.checkpoint.empty() ? "" : detail::run_identity(o, in, train, val);
  if (o.resume) {
    h5::File f = h5::File::open(o.checkpoint);
    if (!h5::has_attr(f.id(), "format") ||
        h5::read_string_attr(f.id(), "format", f.path()) != "cacc-checkpoint")
      throw Error(o.checkpoint + ": not a cacc checkpoint");
    if (h5::read_string_attr(f.id(), "topology", f.path()) != topo.str())
      throw Error(o.checkpoint + ": a checkpoint of another network");
    const std::string there = h5::has_attr(f.id(), "run")
                                  ? h5::read_string_attr(f.id(), "run", f.path())
                                  : std::string("(none recorded)");
    if (there != run)
      throw Error(o.checkpoint + ": a checkpoint of another run (" +
                  (there == "(none recorded)" ? std::string("it records none")
                                              : detail::first_difference(there, run)) +
                  "): resume with the same data and settings, or start without --resume");
    t.set_weights(detail::read_layers(f, "weights", topo));
    best_w = detail::read_layers(f, "best", topo);
    if (o.ema > 0) {
      if (!h5::exists(f.id(), "ema"))
        throw Error(o.checkpoint + ": a checkpoint without weight averaging (drop --ema)");
      ema = detail::read_layers(f, "ema", topo);
    }
    Optimiser<float>::State s;
    s.t = long(h5::read_numeric_attrs<std::int64_t>(f.id(), "optimiser_steps", f.path())[0]);
    for (std::size_t k = 0; k < params.size(); ++k) {
      const std::string m = "optimiser/m" + std::to_string(k),
                        v = "optimiser/v" + std::to_string(k);
      s.m.push_back(h5::exists(f.id(), m) ? h5::read_array<double>(f.id(), m, f.path()).data
                                          : std::vector<double>{});
      s.v.push_back(h5::exists(f.id(), v) ? h5::read_array<double>(f.id(), v, f.path()).data
                                          : std::vector<double>{});
    }
    opt.set_state(std::move(s));
    wait = int(h5::read_numeric_attrs<std::int64_t>(f.id(), "wait", f.path())[0]);
    h.best_epoch = int(h5::read_numeric_attrs<std::int64_t>(f.id(), "best_epoch", f.path())[0]);
    best = h5::read_numeric_attrs<double>(f.id(), "best_value", f.path())[0];
    const auto rs = h5::read_numeric_attrs<std::int64_t>(f.id(), "rng", f.path());
    rng.set_state(
        {std::uint64_t(rs[0]), std::uint64_t(rs[1]), std::uint64_t(rs[2]), std::uint64_t(rs[3])});
    if (h5::exists(f.id(), "history")) {
      const auto a = h5::read_array<double>(f.id(), "history", f.path());
      for (std::size_t e = 0; e < a.dims[0]; ++e) {
        const double* r = a.data.data() + e * 7;
        h.epochs.push_back({int(r[0]), r[1], r[2], r[3], r[4], r[5], r[6], {}});
      }
    }
  }

  std::vector<std::size_t> order(train.n);
  Buffer<float> bx(std::size_t(o.batch_size) * in);
  std::vector<std::uint8_t> by(static_cast<std::size_t>(o.batch_size)), pred;
  for (int epoch = int(h.epochs.size()) + 1; epoch <= o.epochs; ++epoch) {
    const auto t0 = std::chrono::steady_clock::now();
    std::iota(order.begin(), order.end(), 0);
    for (std::size_t k = order.size(); k > 1; --k)
      std::swap(order[k - 1], order[std::size_t(rng.uniform() * double(k))]);
    double loss_sum = 0;
    std::size_t correct = 0, done = 0;
    for (std::size_t s = 0; s < train.n; s += std::size_t(o.batch_size)) {
      const int n = int(std::min<std::size_t>(std::size_t(o.batch_size), train.n - s));
      for (int i = 0; i < n; ++i) {
        const std::size_t j = order[s + std::size_t(i)];
        std::copy_n(train.x + j * in, in, bx.data() + std::size_t(i) * in);
        by[std::size_t(i)] = train.y[j];
      }
      if (o.augment) o.augment(bx.data(), std::size_t(n), rng);
      const float* p = t.forward(bx.data(), n, true);
      for (int i = 0; i < n; ++i) {
        const float* q = p + std::size_t(i) * classes;
        correct += std::size_t(std::max_element(q, q + classes) - q) == by[std::size_t(i)];
      }
      const double l = t.backward(by.data(), o.class_weight, false);
      if (!std::isfinite(l))
        throw Error("training diverged (loss is " + std::to_string(l) + " at epoch " +
                    std::to_string(epoch) + "): lower the learning rate");
      opt.step(params);
      if (o.ema > 0) update_ema();
      loss_sum += l * n, done += std::size_t(n);
      if (o.on_batch)
        o.on_batch(epoch, done, train.n, loss_sum / double(done), double(correct) / double(done));
    }
    EpochLog e;
    e.epoch = epoch;
    e.loss = loss_sum / double(train.n);
    e.accuracy = double(correct) / double(train.n);
    e.learning_rate = opt.config().learning_rate;
    // (set_batchnorm_averaging says whether the network has a BatchNorm at all)
    const bool bn = o.precise_batchnorm > 0 && t.set_batchnorm_averaging(false);
    if (bn || (val && val->n)) {
      Weights live;
      if (o.ema > 0) live = t.weights(), t.set_weights(ema);
      if (bn) {
        detail::estimate_batchnorm(t, train, order, std::min(train.n, o.precise_batchnorm),
                                   o.batch_size, bx);
        if (o.ema > 0) ema = t.weights();
      }
      if (val && val->n) {
        e.val_loss = evaluate(t, *val, pred, o.batch_size, o.class_weight);
        std::size_t ok = 0;
        std::vector<std::size_t> hit(std::size_t(classes), 0), all(std::size_t(classes), 0);
        for (std::size_t i = 0; i < val->n; ++i) {
          ok += pred[i] == val->y[i];
          if (val->y[i] < classes) ++all[val->y[i]], hit[val->y[i]] += pred[i] == val->y[i];
        }
        e.val_accuracy = double(ok) / double(val->n);
        for (std::size_t k = 0; k < all.size(); ++k)
          e.val_recall.push_back(all[k] ? double(hit[k]) / double(all[k]) : NAN);
      }
      if (o.ema > 0) t.set_weights(live);
    }
    e.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    h.epochs.push_back(e);
    const double value = o.monitor == "loss"       ? e.loss
                         : o.monitor == "val_loss" ? e.val_loss
                                                   : e.val_accuracy;
    if (maximise ? value > best : value < best) {
      best = value, wait = 0, h.best_epoch = epoch;
      best_w = model_weights();
    } else {
      ++wait;
    }
    if (o.on_epoch) o.on_epoch(e);
    if (!o.checkpoint.empty())
      detail::save_checkpoint(o.checkpoint, topo, t.weights(), best_w, o.ema > 0 ? &ema : nullptr,
                              opt.state(), rng.state(), h, wait, best, run);
    if (o.patience > 0 && wait >= o.patience) {
      h.stopped_early = true;
      break;
    }
  }
  if (o.restore_best && h.best_epoch > 0)
    t.set_weights(best_w);
  else if (o.ema > 0)
    t.set_weights(ema);
  return h;
}

/// evaluate() and fit() on a trainer of a compiled network.
template <class Seq>
double evaluate(Trainer<Seq, float>& t, const Batch& data, std::vector<std::uint8_t>& pred,
                int batch_size = 32, const std::vector<float>& class_weight = {}) {
  FitModelOf<Seq> m(t);
  return evaluate(m, data, pred, batch_size, class_weight);
}
template <class Seq>
History fit(Trainer<Seq, float>& t, Optimiser<float>& opt, const Batch& train, const Batch* val,
            const FitOptions& o) {
  FitModelOf<Seq> m(t);
  return fit(m, opt, train, val, o);
}

} // namespace cacc::train
