#pragma once
/// \file
/// A training run, independent of the network (net_ops.hpp has the rest): the memory check,
/// grouped splits, cross-validation schemes, ensembles, Keras-like progress, TensorBoard runs,
/// the history (CSV and PNG), the model and the result file cacc-tune reads. cacc-train and
/// every cacc-tune trial trainer are this over their networks; a program includes it in one
/// translation unit (cacc's: in libcacc_train_main).
#include "cacc/jobs/net_ops.hpp"
#include "cacc/jobs/train_options.hpp"

#include "cacc/core/random.hpp"
#include "cacc/data/cross_validation.hpp"
#include "cacc/data/split.hpp"
#include "cacc/data/windows.hpp"
#include "cacc/image/io.hpp"
#include "cacc/io/atomic.hpp"
#include "cacc/io/model_file.hpp"
#include "cacc/io/tensorboard.hpp"
#include "cacc/plot/history.hpp"
#include "cacc/train/fit.hpp"
#include "cacc/train/memory.hpp"

#include <nlohmann/json.hpp>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <chrono>
#include <cmath>
#include <cstdarg>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <iostream>
#include <set>

namespace cacc::jobs {

namespace detail {

/// printf to `out`, nothing when it is nullptr.
[[gnu::format(printf, 2, 3)]] inline void say(std::FILE* out, const char* format, ...) {
  if (!out) return;
  va_list args;
  va_start(args, format);
  std::vfprintf(out, format, args);
  va_end(args);
}

/// Keras-like progress: a bar per epoch while it runs, one line per epoch when it ends.
/// "No Contact" -> "no_contact": a class name as a Keras-style metric suffix.
inline std::string metric_name(std::string_view c) {
  std::string s;
  for (const char ch : c) s += ch == ' ' ? '_' : char(std::tolower(static_cast<unsigned char>(ch)));
  return s;
}

struct Progress {
  std::FILE* out;
  int epochs;
  std::vector<std::string> classes; ///< names, for the per-class recall
  bool tty = out && ::isatty(::fileno(out));
  void batch(int epoch, std::size_t done, std::size_t total, double loss, double acc) const {
    if (!tty) return;
    const int width = 30, filled = int(double(width) * double(done) / double(total));
    say(out, "\rEpoch %d/%d %6zu/%zu [%s%s] - loss: %.4f - accuracy: %.4f", epoch, epochs, done,
        total, std::string(std::size_t(filled), '=').c_str(),
        std::string(std::size_t(width - filled), '.').c_str(), loss, acc);
    std::fflush(out);
  }
  void epoch(const train::EpochLog& e) const {
    say(out, "%sEpoch %d/%d - %.1fs - loss: %.4f - accuracy: %.4f", tty ? "\r\033[K" : "", e.epoch,
        epochs, e.seconds, e.loss, e.accuracy);
    if (std::isfinite(e.val_loss))
      say(out, " - val_loss: %.4f - val_accuracy: %.4f", e.val_loss, e.val_accuracy);
    // Each class's validation recall (" - val_recall_collision: 0.9123"): an accuracy that a
    // large No Contact class carries says nothing about the class that matters.
    for (std::size_t k = 0; k < e.val_recall.size() && k < classes.size(); ++k)
      if (std::isfinite(e.val_recall[k]))
        say(out, " - val_recall_%s: %.4f", metric_name(classes[k]).c_str(), e.val_recall[k]);
    say(out, "\n");
    if (out) std::fflush(out);
  }
};

struct Split {
  std::vector<float> x;
  std::vector<std::uint8_t> y;
  train::Batch batch() const { return {x.data(), y.data(), y.size()}; }
};
inline void take(const TrainData& d, const std::vector<int>& fold, int f, bool in, Split& out) {
  const std::size_t per = d.shape.size();
  for (std::size_t i = 0; i < d.y.size(); ++i)
    if ((fold[i] == f) == in) {
      out.x.insert(out.x.end(), d.x.begin() + std::ptrdiff_t(i * per),
                   d.x.begin() + std::ptrdiff_t((i + 1) * per));
      out.y.push_back(d.y[i]);
    }
}

inline void write_history(const std::string& stem, const train::History& h,
                          const std::string& title, const std::vector<std::string>& classes) {
  io::write_text_atomically(stem + ".csv", [&](std::ostream& os) {
    os << "epoch;loss;accuracy;val_loss;val_accuracy;seconds;learning_rate";
    for (const auto& c : classes) os << ";val_recall_" << metric_name(c);
    os << "\n";
    for (const auto& e : h.epochs) {
      os << e.epoch << ";" << e.loss << ";" << e.accuracy << ";" << e.val_loss << ";"
         << e.val_accuracy << ";" << e.seconds << ";" << e.learning_rate;
      for (std::size_t k = 0; k < classes.size(); ++k)
        os << ";" << (k < e.val_recall.size() ? e.val_recall[k] : double(NAN));
      os << "\n";
    }
  });
  image::write_png(stem + ".png", plot::plot_history(h, title));
}

/// Adds one member's probabilities to an ensemble's sum (the sum's argmax is the mean's).
inline void accumulate(std::vector<float>& sum, const std::vector<float>& p) {
  if (sum.empty()) sum.assign(p.size(), 0.0f);
  for (std::size_t i = 0; i < p.size(); ++i) sum[i] += p[i];
}

/// The class of each row of n x classes probabilities.
inline std::vector<std::uint8_t> argmax_rows(const std::vector<float>& p, std::size_t classes) {
  std::vector<std::uint8_t> out(classes ? p.size() / classes : 0);
  for (std::size_t i = 0; i < out.size(); ++i) {
    const float* q = p.data() + i * classes;
    out[i] = std::uint8_t(std::max_element(q, q + classes) - q);
  }
  return out;
}

inline nlohmann::json epochs_json(const train::History& h) {
  nlohmann::json v = nlohmann::json::array();
  auto num = [](double x) { return std::isfinite(x) ? nlohmann::json(x) : nlohmann::json(); };
  for (const auto& e : h.epochs)
    v.push_back({{"epoch", e.epoch},
                 {"loss", num(e.loss)},
                 {"accuracy", num(e.accuracy)},
                 {"val_loss", num(e.val_loss)},
                 {"val_accuracy", num(e.val_accuracy)},
                 {"seconds", e.seconds}});
  return v;
}

} // namespace detail

/// A model file's name without its ".h5" (M for M.h5; another name as it is): what the files
/// beside it are named by (M.history.csv, M.uncalibrated.h5).
inline std::string model_stem(const std::string& model) {
  return model.size() > 3 && model.ends_with(".h5") ? model.substr(0, model.size() - 3) : model;
}

/// Trains the network `net` describes on `d` as `a` says: first the cross-validations asked for
/// (one model per fold, trained on the rest and early-stopped on a grouped part of it), then,
/// unless a.cv_only, the model (a.ensemble networks, seeds S + 1000 m), early-stopped on a grouped
/// validation part; its history (CSV, PNG) is written before the model and the model before the
/// result file (a.result), so that a model file means a finished run. Returns the outcome the
/// result file holds. Throws cacc::Error before any training on a dataset that does not fit the
/// network or a run above a.max_memory_mb.
inline nlohmann::json run_training(const TrainArgs& a, const TrainData& d, const NetOps& net) {
  const auto started = std::chrono::steady_clock::now();
  nlohmann::json result = {{"status", "completed"}, {"parameters", net.topology.parameters()}};
  if (d.shape != net.topology.input)
    throw Error("the dataset's samples are " + d.shape.str() + ", the network takes " +
                net.topology.input.str());
  if (d.recipe.classes.size() != net.outputs)
    throw Error("the dataset has " + std::to_string(d.recipe.classes.size()) +
                " classes, the network " + std::to_string(net.outputs));
  const std::size_t classes = d.recipe.classes.size();
  { // the memory it will take, before any of it is taken
    const std::size_t batch = std::min<std::size_t>(std::size_t(a.batch_size), d.y.size());
    const double need =
        double(train::training_memory(net.topology).bytes(int(batch), a.threads, d.y.size()));
    result["memory_estimate_mb"] = std::round(need / 1e5) / 10;
    if (const auto over = train::memory_excess(need, a.max_memory_mb))
      throw Error("training this network on " + std::to_string(d.y.size()) +
                  " samples with --batch-size " + std::to_string(batch) + " needs about " +
                  train::memory_text(need) + ", more than " + *over +
                  " (a smaller --batch-size or network)");
  }
  train::FitOptions fo;
  fo.epochs = a.epochs, fo.batch_size = a.batch_size, fo.patience = a.patience,
  fo.monitor = a.monitor, fo.ema = a.ema, fo.precise_batchnorm = a.precise_batchnorm;
  fo.ema_warmup = a.ema_warmup;
  if (const auto profile = dsp::profile_params_for_channels(d.recipe.representation, d.shape.c);
      a.augment && profile) {
    fo.augment = [aug = a.profile_augmentation, p = *profile](float* x, std::size_t n, Rng& r) {
      dsp::augment_profiles(x, n, p, aug, r);
    };
  } else if (a.augment) {
    const auto aug = a.augmentation;
    const DynShape s = d.shape;
    fo.augment = [aug, s](float* x, std::size_t n, Rng& r) {
      image::augment(x, n, s.h, s.w, s.c, aug, r);
    };
  }
  // TensorBoard runs (docs/logging.md): LOG_DIR/[fold_K/]train and .../validation, Keras' tags.
  bool warned_weight = false;
  auto fit_one = [&](const detail::Split& tr, const detail::Split* va, std::uint64_t seed,
                     TrainerOps& t, const std::string& title, const std::string& run, int member) {
    std::unique_ptr<io::EventWriter> tb_train, tb_val;
    if (!a.log_dir.empty()) {
      const std::string base = a.log_dir + (run.empty() ? "" : "/" + run);
      tb_train = std::make_unique<io::EventWriter>(base + "/train");
      if (va) tb_val = std::make_unique<io::EventWriter>(base + "/validation");
    }
    fo.class_weight = a.class_weights
                          ? train::balanced_class_weights(tr.y.data(), tr.y.size(), classes)
                          : std::vector<float>{};
    t.init(train::Init::thesis, seed);
    if (!a.init_weights.empty()) // --init: fine-tuning
      t.model().set_weights(a.init_weights[std::size_t(member) % a.init_weights.size()]);
    t.set_batchnorm_momentum(a.batchnorm_momentum);
    t.set_label_smoothing(a.label_smoothing);
    t.set_dropout(a.dropout);
    train::Optimiser<float> opt(a.optimiser);
    // A weight above 50 (a class 50 times rarer than the largest) makes a few samples decide
    // the loss: said once a run, with the class and its count.
    for (std::size_t k = 0; k < fo.class_weight.size() && !warned_weight; ++k)
      if (fo.class_weight[k] > 50.0f) {
        const auto n = std::size_t(std::count(tr.y.begin(), tr.y.end(), std::uint8_t(k)));
        detail::say(a.out,
                    "warning: class weight %.0f for %s (%zu of %zu training samples): a few "
                    "windows decide its loss; more of them (or --no-class-weights) may serve "
                    "better\n",
                    double(fo.class_weight[k]), d.recipe.classes.at(k).c_str(), n, tr.y.size());
        warned_weight = true;
      }
    detail::Progress prog{.out = a.out, .epochs = a.epochs, .classes = d.recipe.classes};
    fo.on_batch = [&](int e, std::size_t done, std::size_t total, double l, double acc) {
      prog.batch(e, done, total, l, acc);
    };
    fo.on_epoch = [&](const train::EpochLog& e) {
      prog.epoch(e);
      if (tb_train) { // step: the 0-based epoch, as Keras' TensorBoard callback
        tb_train->scalar("epoch_loss", e.loss, e.epoch - 1);
        tb_train->scalar("epoch_accuracy", e.accuracy, e.epoch - 1);
        tb_train->scalar("epoch_learning_rate", e.learning_rate, e.epoch - 1);
      }
      if (tb_val && std::isfinite(e.val_loss)) {
        tb_val->scalar("epoch_loss", e.val_loss, e.epoch - 1);
        tb_val->scalar("epoch_accuracy", e.val_accuracy, e.epoch - 1);
        for (std::size_t k = 0; k < e.val_recall.size() && k < d.recipe.classes.size(); ++k)
          if (std::isfinite(e.val_recall[k]))
            tb_val->scalar("epoch_recall_" + detail::metric_name(d.recipe.classes[k]),
                           e.val_recall[k], e.epoch - 1);
      }
    };
    detail::say(a.out, "%s: %zu training samples, %zu validation\n", title.c_str(), tr.y.size(),
                va ? va->y.size() : 0);
    auto vb = va ? va->batch() : train::Batch{};
    fo.monitor = !a.monitor.empty() ? a.monitor : va && !va->y.empty() ? "val_loss" : "loss";
    return train::fit(t.model(), opt, tr.batch(), va ? &vb : nullptr, fo);
  };

  // Ensemble member m of a model (or fold) seeded s trains with seed s + 1000 m, so that member 0
  // is the single network the same flags train without --ensemble.
  auto member_seed = [](std::uint64_t s, int m) { return s + 1000 * std::uint64_t(m); };
  auto member_title = [&](int m) {
    return a.ensemble > 1 ? ", member " + std::to_string(m + 1) + "/" + std::to_string(a.ensemble)
                          : std::string();
  };
  auto member_run = [&](int m) {
    return a.ensemble > 1 && m > 0 ? "_member_" + std::to_string(m + 1) : std::string();
  };

  // The validation part of the final model (below): groups, as many folds as 1 / fraction.
  const int vk = std::max(2, int(std::lround(1.0 / std::max(a.validation_fraction, 1e-3))));
  const auto stop_fold = data::folds_of_groups(d.group, d.y, classes, vk, unsigned(a.seed) + 17);
  if (a.validation_fraction > 0 && std::find_if(stop_fold.begin(), stop_fold.end(),
                                                [](int f) { return f != 0; }) == stop_fold.end()) {
    const std::size_t groups = std::set<std::int64_t>(d.group.begin(), d.group.end()).size();
    throw Error(d.source + ": the validation part holds out whole groups (logs, runs or time " +
                "blocks) and took all " + std::to_string(groups) +
                " of them, leaving nothing to train on: give more, or --validation-fraction 0 " +
                "to train on all without validation");
  }

  // Cross-validation over whole groups (or, to show the leak, random folds), joints, (joint,
  // class) pairs or runs (cacc/data/cross_validation.hpp): one model per fold, trained on the
  // rest and early-stopped on a grouped part of it.
  const data::CvSamples samples{d.y, d.group, d.joint, d.recipe.classes, d.source};
  auto run_scheme = [&](const data::CvScheme& scheme) {
    const int k = int(scheme.names.size());
    const auto r = data::cross_validate(
        scheme, d.y, stop_fold, a.validation_fraction > 0,
        [&](int f, const std::vector<int>& part) {
          detail::Split tr, stop, va;
          detail::take(d, part, 0, true, tr);
          detail::take(d, part, 1, true, stop);
          detail::take(d, part, -1, true, va);
          std::vector<float> sum; // the members' summed probabilities
          const auto vb = va.batch();
          train::History h;
          for (int m = 0; m < a.ensemble; ++m) {
            const std::uint64_t seed = member_seed(a.seed + std::uint64_t(f), m);
            const auto trainer = net.make(a.threads, seed);
            TrainerOps& t = *trainer;
            const auto hm = fit_one(tr, stop.y.empty() ? nullptr : &stop, seed, t,
                                    "fold " + std::to_string(f + 1) + "/" + std::to_string(k) +
                                        scheme.names[std::size_t(f)] + member_title(m),
                                    scheme.unit + "_" + std::to_string(f + 1) + member_run(m), m);
            if (m == 0) h = hm;
            detail::accumulate(sum, train::probabilities(t.model(), vb, a.batch_size));
          }
          const auto pred = detail::argmax_rows(sum, classes);
          std::size_t ok = 0;
          for (std::size_t i = 0; i < pred.size(); ++i) ok += pred[i] == va.y[i];
          detail::say(a.out, "fold %d/%d%s: val_accuracy %.4f (best epoch %d)\n", f + 1, k,
                      scheme.names[std::size_t(f)].c_str(),
                      pred.empty() ? NAN : double(ok) / double(pred.size()), h.best_epoch);
          return pred;
        });
    // "SCHEME: val_accuracy M +- SD (pooled P)", and the same in the result file.
    detail::say(a.out, "%s: val_accuracy %.4f +- %.4f (pooled %.4f)\n", scheme.title.c_str(),
                r.mean, r.sd, r.pooled);
    result[scheme.key] = {
        {"mean", r.mean}, {"std", r.sd}, {"pooled", r.pooled}, {"folds", r.folds}};
    return r;
  };
  if (a.kfold > 1) {
    run_scheme(data::kfold_scheme(samples, a.kfold, a.random_folds, unsigned(a.seed)));
    result["kfold"]["k"] = a.kfold;
  }
  if (a.leave_one_joint_out) {
    std::vector<int> joints;
    run_scheme(data::joint_scheme(samples, &joints));
    result["leave_one_joint_out"]["joints"] = joints;
  }
  if (a.leave_pair_out) {
    std::vector<std::pair<int, int>> pairs;
    const auto scheme = data::pair_scheme(samples, &pairs);
    const auto r = run_scheme(scheme);
    nlohmann::json per_pair = nlohmann::json::array();
    for (std::size_t f = 0; f < pairs.size(); ++f)
      per_pair.push_back({{"joint", pairs[f].first},
                          {"class", d.recipe.classes.at(std::size_t(pairs[f].second))},
                          {"windows", r.sizes[f]},
                          {"accuracy", r.folds[f]}});
    result["leave_pair_out"]["pairs"] = per_pair;
  }
  if (a.leave_one_run_out) {
    const auto scheme = data::run_scheme(samples);
    run_scheme(scheme);
    result["leave_one_run_out"]["runs"] = scheme.names.size();
  }
  if (a.cv_only) { // (the caller makes sure some cross-validation ran)
    result["train_seconds"] =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
    if (!a.result.empty())
      io::write_text_atomically(a.result, [&](std::ostream& os) { os << result.dump(1) << "\n"; });
    return result;
  }

  // The model: trained on the training part, early-stopped on a grouped validation part.
  // Without a validation part (--validation-fraction 0) it trains on every sample.
  detail::Split tr, va;
  if (a.validation_fraction > 0) {
    detail::take(d, stop_fold, 0, false, tr);
    detail::take(d, stop_fold, 0, true, va);
  } else {
    tr.x = d.x, tr.y = d.y;
  }
  fo.checkpoint = a.checkpoint, fo.resume = a.resume;
  std::vector<Weights> members;
  std::vector<train::History> histories;
  std::vector<double> member_acc;
  std::vector<float> sum; // the members' summed validation probabilities
  std::vector<std::uint8_t> pred;
  const auto vb = va.batch();
  for (int m = 0; m < a.ensemble; ++m) {
    const std::uint64_t seed = member_seed(a.seed, m);
    const auto trainer = net.make(a.threads, seed);
    TrainerOps& t = *trainer;
    fo.run = "seed=" + std::to_string(seed) +
             " optimiser=" + std::to_string(int(a.optimiser.kind)) +
             " learning_rate=" + std::to_string(a.optimiser.learning_rate) +
             " augment=" + (a.augment ? "1" : "0");
    histories.push_back(fit_one(tr, a.validation_fraction > 0 ? &va : nullptr, seed, t,
                                "model" + member_title(m),
                                m > 0 ? "member_" + std::to_string(m + 1) : std::string(), m));
    members.push_back(t.model().weights());
    if (!va.y.empty()) {
      const auto p = train::probabilities(t.model(), vb, a.batch_size);
      detail::accumulate(sum, p);
      const auto own = detail::argmax_rows(p, classes);
      member_acc.push_back(
          train::Confusion(classes, va.y.data(), own.data(), va.y.size()).accuracy());
      if (a.ensemble > 1)
        detail::say(a.out, "member %d/%d: validation accuracy %.4f\n", m + 1, a.ensemble,
                    member_acc.back());
    }
  }
  const train::History& h = histories.front();
  double val_acc = NAN;
  if (!va.y.empty()) {
    pred = detail::argmax_rows(sum, classes);
    val_acc = train::Confusion(classes, va.y.data(), pred.data(), va.y.size()).accuracy();
  }
  std::string stem = a.model;
  if (!a.log_dir.empty()) {
    std::filesystem::create_directories(a.log_dir);
    stem = a.log_dir + "/history";
  } else if (model_stem(a.model) != a.model) {
    stem = model_stem(a.model) + ".history";
  }
  // The history first, the model last: a model file means a finished run. When either fails
  // (a full disk), the history files this run created go too: they describe no model.
  std::vector<std::string> written;
  try {
    auto history = [&](const std::string& s, const train::History& hm, const std::string& title) {
      for (const char* ext : {".csv", ".png"})
        if (!std::filesystem::exists(s + ext)) written.push_back(s + ext);
      detail::write_history(s, hm, title, d.recipe.classes);
    };
    history(stem, h, "cacc-train: " + a.model);
    for (int m = 1; m < a.ensemble; ++m)
      history(stem + ".member_" + std::to_string(m + 1), histories[std::size_t(m)],
              "cacc-train: " + a.model + member_title(m));
    char when[32];
    const std::time_t now = std::time(nullptr);
    std::strftime(when, sizeof when, "%Y-%m-%dT%H:%M:%SZ", std::gmtime(&now));
    io::save_model(
        a.staged_model.empty() ? a.model : a.staged_model, net.topology,
        std::span<const Weights>(members), d.recipe.classes,
        with_recipe({{"trained_with", a.command},
                     {"trained_on", d.source},
                     {"trained_at", when},
                     {"seed", std::to_string(a.seed)},
                     {"dropout", a.dropout >= 0 ? std::to_string(a.dropout) : "per layer"},
                     {"epochs_run", std::to_string(h.epochs.size())},
                     {"best_epoch", std::to_string(h.best_epoch)},
                     {"val_accuracy", std::to_string(val_acc)}},
                    d.recipe));
  } catch (...) {
    std::error_code ec;
    for (const auto& f : written) std::filesystem::remove(f, ec);
    throw;
  }
  if (a.ensemble > 1)
    detail::say(a.out, "ensemble of %d; best epochs", a.ensemble);
  else
    detail::say(a.out, "best epoch");
  for (const auto& hm : histories) detail::say(a.out, " %d", hm.best_epoch);
  detail::say(a.out, " of %zu; validation accuracy %.4f\n", h.epochs.size(), val_acc);
  result["epochs"] = detail::epochs_json(h);
  result["best_epoch"] = h.best_epoch;
  result["ensemble"] = a.ensemble;
  if (a.ensemble > 1) result["member_val_accuracy"] = member_acc;
  result["val_accuracy"] = std::isfinite(val_acc) ? nlohmann::json(val_acc) : nlohmann::json();
  const double vl = h.best_epoch >= 1 ? h.epochs[std::size_t(h.best_epoch - 1)].val_loss : NAN;
  result["val_loss"] = std::isfinite(vl) ? nlohmann::json(vl) : nlohmann::json();
  result["model"] = a.model;
  result["train_seconds"] =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  if (!a.result.empty())
    io::write_text_atomically(a.result, [&](std::ostream& os) { os << result.dump(1) << "\n"; });
  detail::say(a.out, "saved %s; history %s.csv, %s.png\n",
              (a.staged_model.empty() ? a.model : a.staged_model).c_str(), stem.c_str(),
              stem.c_str());
  return result;
}

/// The class probabilities of n samples (n x classes) under weights of the network type (an
/// ensemble's members: their mean), the batch split over `threads` threads.
inline std::vector<float> predict_probabilities(const NetOps& net, std::span<const Weights> members,
                                                const std::vector<float>& x, int threads = 1) {
  const auto p =
      make_ensemble(members, [&](const Weights& w) { return net.predictor(w, threads); });
  const std::size_t in = p->input_shape().size(), out = p->output_size();
  if (x.size() % in) throw Error("predict: the samples are not of the network's input size");
  std::vector<float> y(x.size() / in * out);
  p->forward_batch(x, y);
  return y;
}

/// Batch-1 inference latency of the network type (its inference Network on this thread: median
/// and p99 of 200 forward passes after 30 warm-up ones).
inline Latency inference_latency(const NetOps& net) {
  // he_uniform weights of a new trainer: the time does not depend on their values
  const auto p = net.predictor(net.make(1, 1)->model().weights(), 1);
  std::vector<float> x(p->input_shape().size()), y(p->output_size());
  Rng r(3);
  for (auto& v : x) v = float(r.uniform());
  using clock = std::chrono::steady_clock;
  std::vector<double> us;
  for (int i = 0; i < 230; ++i) {
    const auto t0 = clock::now();
    p->forward_batch(x, y); // one sample
    const double dt = std::chrono::duration<double, std::micro>(clock::now() - t0).count();
    if (i >= 30) us.push_back(dt); // warm-up
  }
  std::sort(us.begin(), us.end());
  return {us[us.size() / 2], us[std::min(us.size() - 1, us.size() * 99 / 100)]};
}

} // namespace cacc::jobs
