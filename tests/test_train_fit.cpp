// The training engine, continued (test_train.cpp holds the module and the gradients): optimiser
// steps against PyTorch and Keras, metrics against scikit-learn, fitting, early stopping, resume.
#include "cacc/core/network.hpp"
#include "cacc/data/windows.hpp"
#include "cacc/dsp/representation.hpp"
#include "cacc/io/model_file.hpp"
#include "cacc/layers/layers.hpp"
#include "cacc/models/profile.hpp"
#include "cacc/models/thesis.hpp"
#include "cacc/sim/simulator.hpp"
#include "cacc/train.hpp"
#include "common/files.hpp"

#include <boost/test/unit_test.hpp>

#include <malloc.h>

#include <algorithm>
#include <filesystem>
#include <thread>

#include <cmath>
#include <unistd.h>

using namespace cacc;

using test::fixture;

BOOST_AUTO_TEST_SUITE(optimisers)

BOOST_AUTO_TEST_CASE(two_steps_equal_pytorch) {
  h5::File f = h5::File::open(fixture("optimiser_steps.h5"));
  auto get = [&](const char* n) { return h5::read_array<float>(f.id(), n, f.path()).data; };
  const auto p0 = get("p0"), g1 = get("g1"), g2 = get("g2");
  auto run = [&](train::OptimiserConfig c) {
    Buffer<float> p(p0.begin(), p0.end()), g;
    train::Optimiser<float> opt(c);
    for (const auto* gi : {&g1, &g2}) {
      g.assign(gi->begin(), gi->end());
      opt.step({{&p, &g, 0}});
    }
    return p;
  };
  auto check = [&](const Buffer<float>& got, const char* name) {
    const auto want = get(name);
    float worst = 0;
    for (std::size_t i = 0; i < want.size(); ++i)
      worst = std::max(worst, std::abs(got[i] - want[i]));
    BOOST_TEST(worst <= 4e-7f, name << ": " << worst); // one float ulp at |p| ~ 2-4
  };
  using K = train::OptimiserKind;
  auto sgd = train::OptimiserConfig::keras(K::sgd);
  sgd.momentum = 0.9;
  check(run(sgd), "sgd");
  sgd.nesterov = true;
  check(run(sgd), "nesterov");
  check(run(train::OptimiserConfig::keras(K::rmsprop)), "rmsprop");
  auto adam = train::OptimiserConfig::keras(K::adam);
  adam.torch_adam = true;
  check(run(adam), "adam_torch");
  // Decoupled weight decay on a kernel: PyTorch's AdamW.
  adam.weight_decay = 0.05;
  Buffer<float> p(p0.begin(), p0.end()), g;
  train::Optimiser<float> opt(adam);
  for (const auto* gi : {&g1, &g2}) {
    g.assign(gi->begin(), gi->end());
    opt.step({{&p, &g, 0, /*kernel=*/true}});
  }
  check(p, "adamw_torch");
  // ... and none on a bias.
  check(run(adam), "adam_torch");
}

BOOST_AUTO_TEST_CASE(keras_adam_by_hand) {
  // Keras: alpha = lr sqrt(1 - b2^t) / (1 - b1^t); p -= alpha m / (sqrt(v) + eps). One step from
  // zero moments with g = 0.5: m = 0.05, v = 0.00025, alpha = 1e-3 * sqrt(0.001) / 0.1.
  Buffer<float> p = {1.0f}, g = {0.5f};
  train::Optimiser<float> opt(train::OptimiserConfig::keras(train::OptimiserKind::adam));
  opt.step({{&p, &g, 0}});
  const double alpha = 1e-3 * std::sqrt(0.001) / 0.1;
  const double want = 1.0 - alpha * 0.05 / (std::sqrt(0.00025) + 1e-7);
  BOOST_TEST(std::abs(double(p[0]) - want) < 1e-7);
  BOOST_TEST(train::OptimiserConfig::keras(train::OptimiserKind::sgd).learning_rate == 0.01);
  BOOST_CHECK_THROW(train::OptimiserConfig::parse("adagrad"), Error);
}

BOOST_AUTO_TEST_SUITE_END()

BOOST_AUTO_TEST_SUITE(metrics)

BOOST_AUTO_TEST_CASE(report_equals_scikit_learn) {
  h5::File f = h5::File::open(fixture("reports.h5"));
  for (int i = 0; i < 3; ++i) {
    const std::string g = "case" + std::to_string(i);
    h5::Handle grp = h5::open_group(f.id(), g, f.path());
    const auto yt = h5::read_array<std::int64_t>(grp.get(), "y_true", f.path()).data;
    const auto yp = h5::read_array<std::int64_t>(grp.get(), "y_pred", f.path()).data;
    const auto names = h5::read_string_attrs(grp.get(), "names", f.path());
    const int digits = int(h5::read_numeric_attrs<std::int64_t>(grp.get(), "digits", f.path())[0]);
    const std::string want = h5::read_string_attr(grp.get(), "report", f.path());
    const auto cm_want = h5::read_array<std::int64_t>(grp.get(), "confusion", f.path()).data;
    std::vector<std::uint8_t> a(yt.begin(), yt.end()), b(yp.begin(), yp.end());
    const train::Confusion cm(names.size(), a.data(), b.data(), a.size());
    for (std::size_t k = 0; k < cm_want.size(); ++k) BOOST_TEST(cm.m[k] == std::size_t(cm_want[k]));
    BOOST_TEST(train::classification_report(cm, names, digits) == want, g);
  }
}

BOOST_AUTO_TEST_SUITE_END()

BOOST_AUTO_TEST_SUITE(fitting)

namespace {
using Small = Sequential<Input<8, 8, 1>, Conv2D<4, 3, Act::relu>, BatchNorm, MaxPool2D<2>,
                         Dropout<0.2f>, Flatten, Dense<3>, Softmax>;
/// Bars: class 0 horizontal, 1 vertical, 2 diagonal, at random places, with noise.
void bars(std::size_t n, std::uint64_t seed, std::vector<float>& x, std::vector<std::uint8_t>& y) {
  Rng r(seed);
  x.assign(n * 64, 0.0f), y.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    y[i] = std::uint8_t(r.integer(0, 2));
    const int at = r.integer(1, 6);
    for (int k = 0; k < 8; ++k) {
      const int yy = y[i] == 0 ? at : k, xx = y[i] == 1 ? at : y[i] == 0 ? k : (k + at) % 8;
      x[i * 64 + std::size_t(yy * 8 + xx)] = 1.0f;
    }
    for (int k = 0; k < 64; ++k) x[i * 64 + std::size_t(k)] += float(0.3 * r.normal());
  }
}
} // namespace

BOOST_AUTO_TEST_CASE(learns_bars) {
  std::vector<float> x, vx;
  std::vector<std::uint8_t> y, vy, pred;
  bars(600, 1, x, y);
  bars(300, 2, vx, vy);
  train::Trainer<Small, float> t(2, 3);
  train::Optimiser<float> opt(train::OptimiserConfig::keras(train::OptimiserKind::adam));
  train::FitOptions o;
  o.epochs = 30;
  o.monitor = "val_accuracy";
  o.patience = 3;
  const train::Batch tr{x.data(), y.data(), y.size()}, va{vx.data(), vy.data(), vy.size()};
  const auto h = train::fit(t, opt, tr, &va, o);
  train::evaluate(t, va, pred);
  const train::Confusion cm(3, vy.data(), pred.data(), vy.size());
  BOOST_TEST(cm.accuracy() >= 0.95, "validation accuracy " << cm.accuracy());
  const auto& best = h.epochs[std::size_t(h.best_epoch - 1)];
  BOOST_TEST(best.val_accuracy == cm.accuracy()); // best weights restored
  // Each class's recall is that of the restored weights' confusion matrix.
  BOOST_TEST_REQUIRE(best.val_recall.size() == 3u);
  for (std::size_t c = 0; c < 3; ++c) BOOST_TEST(best.val_recall[c] == cm.recall(c), c);
}

BOOST_AUTO_TEST_CASE(learns_contact_states_from_simulated_logs) {
  // Windows of two simulated logs (every joint, fixed-dB spectra) train a small BatchNorm net with
  // the app's defaults (Adam 1e-3, class weights, weight averaging); a third log it never saw is
  // scored. Measured: 0.83 on this machine; the bar leaves room for other SIMD paths. The logs
  // use the legacy sensing model, whose classes these level-keeping spectra separate; on the
  // calibrated simulator's logs (weaker contacts, quieter sensing) the same recipe reaches 0.44,
  // which is the simulator-realism issue's re-measurement, not this test's subject.
  using Net = Sequential<Input<32, 32, 3>, Conv2D<8, 3, Act::relu>, BatchNorm, MaxPool2D<4>,
                         Conv2D<16, 3, Act::relu>, BatchNorm, MaxPool2D<2>, Flatten,
                         Dense<32, Act::relu>, Dense<3>, Softmax>;
  std::vector<io::TorqueLog> logs;
  for (std::uint64_t s : {41, 42, 43})
    logs.push_back(sim::simulate({.seed = s, .sensor = sim::SensorModel::legacy()}));
  dsp::WindowTensor<dsp::repr::FixedDb> tensor;
  auto windows = [&](std::size_t l, std::vector<float>& x, std::vector<std::uint8_t>& y) {
    const auto [lo, hi] = data::window_range(logs[l], {});
    std::vector<double> w(100);
    std::size_t per_class[3] = {};
    for (std::int64_t ms = lo; ms <= hi; ms += 7)
      for (std::size_t j = 0; j < 7; ++j) {
        const std::uint8_t c = logs[l].label[logs[l].index_at(ms)];
        if (c > 2 || (c < 2 && per_class[c] >= 600)) continue; // every collision, 600 of the rest
        ++per_class[c];
        data::window_at(logs[l], j, ms, {}, w);
        x.resize(x.size() + 3072);
        tensor.compute(w, x.data() + x.size() - 3072);
        y.push_back(c);
      }
  };
  std::vector<float> x, vx;
  std::vector<std::uint8_t> y, vy, pred;
  windows(0, x, y), windows(1, x, y), windows(2, vx, vy);
  train::Trainer<Net, float> t(2, 5);
  train::Optimiser<float> opt(train::OptimiserConfig::keras(train::OptimiserKind::adam));
  train::FitOptions o;
#ifdef CACC_SANITIZED
  o.epochs = 1; // 40 s of the sanitizer stage for 8 epochs: there the path runs, the bar is the
                // Release build's
#else
  o.epochs = 8;
#endif
  o.ema = 0.99;
  o.class_weight = train::balanced_class_weights(y.data(), y.size(), 3);
  const train::Batch tr{x.data(), y.data(), y.size()}, va{vx.data(), vy.data(), vy.size()};
  train::fit(t, opt, tr, nullptr, o);
  train::evaluate(t, va, pred);
  const train::Confusion cm(3, vy.data(), pred.data(), vy.size());
  BOOST_TEST_MESSAGE("accuracy on the unseen log: " << cm.accuracy());
#ifndef CACC_SANITIZED
  BOOST_TEST(cm.accuracy() >= 0.70, "accuracy on the unseen log " << cm.accuracy());
#else
  BOOST_TEST(pred.size() == vy.size());
#endif
}

BOOST_AUTO_TEST_CASE(stops_after_patience_epochs_without_improvement) {
  // Learning rate 0 and no BatchNorm or dropout: val_loss never changes, so the best epoch is the
  // first and training stops `patience` epochs later.
  using Flat = Sequential<Input<8, 8, 1>, Flatten, Dense<3>, Softmax>;
  std::vector<float> x;
  std::vector<std::uint8_t> y;
  bars(100, 5, x, y);
  train::Trainer<Flat, float> t(1, 3);
  auto c = train::OptimiserConfig::keras(train::OptimiserKind::sgd);
  c.learning_rate = 0;
  train::Optimiser<float> opt(c);
  train::FitOptions o;
  o.epochs = 50, o.monitor = "val_loss", o.patience = 3;
  const train::Batch b{x.data(), y.data(), y.size()};
  const auto h = train::fit(t, opt, b, &b, o);
  BOOST_TEST(h.stopped_early);
  BOOST_TEST(h.best_epoch == 1);
  BOOST_TEST(h.epochs.size() == 4u);
  BOOST_CHECK_THROW(train::fit(t, opt, b, nullptr, o), Error); // val_loss without validation data
}

BOOST_AUTO_TEST_CASE(resume_continues_exactly) {
  std::vector<float> x;
  std::vector<std::uint8_t> y;
  bars(200, 4, x, y);
  const train::Batch tr{x.data(), y.data(), y.size()};
  const test::TempDir tmp;
  const std::string ck = tmp / "ck.h5";
  std::vector<float> vx;
  std::vector<std::uint8_t> vy;
  bars(60, 5, vx, vy);
  const train::Batch va{vx.data(), vy.data(), vy.size()};
  auto run = [&](int epochs, bool resume) {
    train::Trainer<Small, float> t(2, 9);
    train::Optimiser<float> opt(train::OptimiserConfig::keras(train::OptimiserKind::adam));
    train::FitOptions o;
    o.epochs = epochs, o.patience = 0, o.checkpoint = ck, o.resume = resume;
    o.class_weight = {1.0f, 2.0f, 0.5f};
    train::fit(t, opt, tr, &va, o);
    return t.weights();
  };
  const auto straight = run(4, false);
  run(2, false);
  const auto resumed = run(4, true);
  for (std::size_t i = 0; i < straight.layers.size(); ++i)
    BOOST_TEST(straight.layers[i].arrays == resumed.layers[i].arrays);
}

// A checkpoint records what it belongs to; resuming it with other data or settings is refused
// with the difference named (it used to continue and label the result with the new settings).
BOOST_AUTO_TEST_CASE(resume_refuses_a_checkpoint_of_another_run) {
  std::vector<float> x, x2;
  std::vector<std::uint8_t> y, y2;
  bars(100, 4, x, y);
  bars(100, 7, x2, y2);
  const test::TempDir tmp;
  const std::string ck = tmp / "ck.h5";
  auto run = [&](const std::vector<float>& xs, const std::vector<std::uint8_t>& ys, int batch,
                 const std::string& run_id, bool resume) {
    const train::Batch tr{xs.data(), ys.data(), ys.size()};
    train::Trainer<Small, float> t(1, 9);
    train::Optimiser<float> opt(train::OptimiserConfig::keras(train::OptimiserKind::adam));
    train::FitOptions o;
    o.epochs = 2, o.patience = 0, o.checkpoint = ck, o.resume = resume, o.batch_size = batch;
    o.run = run_id;
    train::fit(t, opt, tr, nullptr, o);
  };
  auto refusal = [&](auto&& f) {
    try {
      f();
    } catch (const Error& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  run(x, y, 32, "seed=3", false);
  BOOST_TEST(refusal([&] { run(x, y, 32, "seed=3", true); }) == "no error");
  const auto batch = refusal([&] { run(x, y, 16, "seed=3", true); });
  BOOST_TEST(batch.find(ck + ": a checkpoint of another run (batch_size 32 there, 16 here)") == 0u,
             batch);
  const auto seed = refusal([&] { run(x, y, 32, "seed=4", true); });
  BOOST_TEST(seed.find("(seed 3 there, 4 here)") != std::string::npos, seed);
  const auto data = refusal([&] { run(x2, y2, 32, "seed=3", true); });
  BOOST_TEST(data.find("(data ") != std::string::npos, data);
}

BOOST_AUTO_TEST_CASE(trained_weights_run_the_same_in_the_inference_network) {
  // After training, evaluation mode (moving statistics) and the compiled Network (BatchNorm folded
  // or fused) must give the same probabilities.
  std::vector<float> x;
  std::vector<std::uint8_t> y;
  bars(300, 6, x, y);
  train::Trainer<Small, float> t(2, 2);
  train::Optimiser<float> opt(train::OptimiserConfig::keras(train::OptimiserKind::adam));
  train::FitOptions o;
  o.epochs = 3, o.patience = 0;
  train::fit(t, opt, train::Batch{x.data(), y.data(), y.size()}, nullptr, o);
  const float* p = t.forward(x.data(), 50, false);
  std::vector<float> want(p, p + 150), got(150);
  auto net = make_network<Small>(t.weights());
  net->forward_batch(std::span<const float>(x.data(), 50 * 64), got);
  float worst = 0;
  for (std::size_t i = 0; i < got.size(); ++i) worst = std::max(worst, std::abs(got[i] - want[i]));
  BOOST_TEST(worst < 1e-5f);
}

BOOST_AUTO_TEST_CASE(class_weights_are_max_over_count) {
  const std::vector<std::uint8_t> y = {0, 0, 0, 0, 1, 1, 2};
  const auto w = train::balanced_class_weights(y.data(), y.size(), 3);
  BOOST_TEST(w[0] == 1.0f);
  BOOST_TEST(w[1] == 2.0f);
  BOOST_TEST(w[2] == 4.0f);
}

BOOST_AUTO_TEST_SUITE_END()

BOOST_AUTO_TEST_SUITE(precise_batchnorm)

namespace {
/// Per-channel mean of the batch means and of the unbiased batch variances of n x per x c values
/// (channels last) in batches of b samples: precise BatchNorm's statistics, computed here by hand.
std::pair<std::vector<double>, std::vector<double>>
batch_average(const float* x, std::size_t batches, std::size_t b, std::size_t per, std::size_t c) {
  std::vector<double> mean(c, 0.0), var(c, 0.0);
  for (std::size_t k = 0; k < batches; ++k)
    for (std::size_t ch = 0; ch < c; ++ch) {
      double s = 0, ss = 0;
      const std::size_t m = b * per;
      for (std::size_t i = 0; i < m; ++i) s += x[(k * m + i) * c + ch];
      const double mu = s / double(m);
      for (std::size_t i = 0; i < m; ++i) ss += std::pow(x[(k * m + i) * c + ch] - mu, 2);
      mean[ch] += mu / double(batches), var[ch] += ss / double(m - 1) / double(batches);
    }
  return {mean, var};
}
template <class V>
double worst_difference(const V& got, const std::vector<double>& want) {
  double w = 0;
  for (std::size_t i = 0; i < want.size(); ++i)
    w = std::max(w, std::abs(double(got[i]) - want[i]) / std::max(1.0, std::abs(want[i])));
  return w;
}
} // namespace

BOOST_AUTO_TEST_CASE(the_moving_statistics_become_the_average_batch_statistics) {
  // Two BatchNorms, the second behind a Dropout: 27 samples in batches of 8 are 3 full batches
  // (the last 3 samples are not used). The first's statistics come from the data alone; the
  // second's from the training-mode activations without dropout.
  using Net = Sequential<Input<4, 4, 2>, BatchNorm, Conv2D<3, 3, Act::relu>, Dropout<0.5f>,
                         BatchNorm, Flatten, Dense<3>, Softmax>;
  train::Trainer<Net, float> t(2, 7);
  Rng r(11);
  std::vector<float> x(27 * 32);
  for (std::size_t i = 0; i < x.size(); ++i) x[i] = float(3.0 + 2.0 * r.normal() + (i % 2));
  const auto [m1, v1] = batch_average(x.data(), 3, 8, 16, 2);
  std::vector<float> acts; // the second BatchNorm's inputs, batch by batch
  for (std::size_t k = 0; k < 3; ++k) {
    t.forward(x.data() + k * 8 * 32, 8, true, false);
    acts.insert(acts.end(), t.activation(3).begin(), t.activation(3).end());
  }
  const auto [m2, v2] = batch_average(acts.data(), 3, 8, 16, 3);
  const Weights before = t.weights();
  const auto rng = t.rng().state();
  BOOST_TEST(t.estimate_batchnorm(x.data(), 27, 8));
  const Weights w = t.weights();
  BOOST_TEST(worst_difference(w.layers[0].arrays[2], m1) < 1e-6);
  BOOST_TEST(worst_difference(w.layers[0].arrays[3], v1) < 1e-6);
  BOOST_TEST(worst_difference(w.layers[3].arrays[2], m2) < 1e-6);
  BOOST_TEST(worst_difference(w.layers[3].arrays[3], v2) < 1e-6);
  BOOST_TEST(t.rng().state() == rng);               // no dropout mask was drawn
  for (std::size_t i = 0; i < w.layers.size(); ++i) // nothing else changed
    for (std::size_t j = 0; j < w.layers[i].arrays.size(); ++j)
      if (!(w.layers[i].arrays.size() == 4 && j >= 2))
        BOOST_TEST(w.layers[i].arrays[j] == before.layers[i].arrays[j]);
  // Afterwards the statistics are momentum averages again: one pass moves them by 1 % (0.99).
  t.forward(x.data(), 8, true);
  const auto [b1, bv1] = batch_average(x.data(), 1, 8, 16, 2);
  std::vector<double> want(2);
  for (std::size_t ch = 0; ch < 2; ++ch) want[ch] = 0.99 * m1[ch] + 0.01 * b1[ch];
  BOOST_TEST(worst_difference(t.weights().layers[0].arrays[2], want) < 1e-6);
  // Fewer samples than a batch: one batch of them all.
  train::Trainer<Net, float> u(1, 7);
  BOOST_TEST(u.estimate_batchnorm(x.data(), 5, 8));
  const auto [m5, v5] = batch_average(x.data(), 1, 5, 16, 2);
  BOOST_TEST(worst_difference(u.weights().layers[0].arrays[3], v5) < 1e-6);
  // A network without BatchNorm: nothing to do.
  train::Trainer<Sequential<Input<4, 4, 2>, Flatten, Dense<3>, Softmax>, float> flat(1, 1);
  BOOST_TEST(!flat.estimate_batchnorm(x.data(), 27, 8));
}

BOOST_AUTO_TEST_CASE(fit_keeps_the_statistics_of_the_network_it_trained) {
  // BatchNorm first, one epoch of 64 samples in one batch: precise BatchNorm over them all makes
  // the statistics the data's own mean and unbiased variance whatever the order; Keras' moving
  // average after one step is 0.99 x its start + 0.01 x the batch's. The trained weights are the
  // same either way (the statistics are not used in training).
  using Net = Sequential<Input<8, 8, 1>, BatchNorm, Flatten, Dense<3>, Softmax>;
  std::vector<float> x;
  std::vector<std::uint8_t> y;
  fitting::bars(64, 9, x, y);
  const auto [mean, var] = batch_average(x.data(), 1, 64, 64, 1);
  auto run = [&](std::size_t precise, double ema) {
    train::Trainer<Net, float> t(1, 3);
    train::Optimiser<float> opt(train::OptimiserConfig::keras(train::OptimiserKind::adam));
    train::FitOptions o;
    o.epochs = 1, o.batch_size = 64, o.ema = ema, o.precise_batchnorm = precise;
    const train::Batch b{x.data(), y.data(), y.size()};
    const auto h = train::fit(t, opt, b, &b, o);
    return std::pair{t.weights(), h.epochs[0].loss};
  };
  const auto [precise, loss_p] = run(64, 0);
  const auto [keras, loss_k] = run(0, 0);
  BOOST_TEST(worst_difference(precise.layers[0].arrays[2], mean) < 1e-6);
  BOOST_TEST(worst_difference(precise.layers[0].arrays[3], var) < 1e-6);
  BOOST_TEST(worst_difference(keras.layers[0].arrays[2], {0.01 * mean[0]}) < 1e-6);
  BOOST_TEST(worst_difference(keras.layers[0].arrays[3], {0.99 + 0.01 * var[0]}) < 1e-6);
  BOOST_TEST(loss_p == loss_k);
  BOOST_TEST(precise.layers[2].arrays[0] == keras.layers[2].arrays[0]);
  // With weight averaging the kept network is the average, its statistics re-estimated on it.
  const auto [averaged, loss_a] = run(1000, 0.99);
  BOOST_TEST(worst_difference(averaged.layers[0].arrays[2], mean) < 1e-6);
  BOOST_TEST(averaged.layers[2].arrays[0] != keras.layers[2].arrays[0]);
}

BOOST_AUTO_TEST_SUITE_END()

BOOST_AUTO_TEST_SUITE(weight_average)

BOOST_AUTO_TEST_CASE(the_warm_up_averages_as_tensorflow_does) {
  // Two Adam steps on one full batch (one a epoch), replayed by hand on a second trainer; the
  // kept average after them: m_t w-averaging with m_t = min(0.99, (1 + t) / (10 + t)) when warmed
  // up (2/11, then 3/12), 0.99 when not.
  using Flat = Sequential<Input<8, 8, 1>, Flatten, Dense<3>, Softmax>;
  std::vector<float> x;
  std::vector<std::uint8_t> y;
  fitting::bars(64, 4, x, y);
  std::vector<std::vector<float>> w; // w0, w1, w2: the dense kernel after 0, 1, 2 steps
  {
    train::Trainer<Flat, float> t(1, 3);
    train::Optimiser<float> opt(train::OptimiserConfig::keras(train::OptimiserKind::adam));
    auto params = t.parameters();
    for (int s = 0; s <= 2; ++s) {
      w.push_back(t.weights().layers[1].arrays[0]);
      if (s == 2) break;
      t.forward(x.data(), 64, true);
      t.backward(y.data());
      opt.step(params);
    }
  }
  auto averaged = [&](bool warmup) {
    train::Trainer<Flat, float> t(1, 3);
    train::Optimiser<float> opt(train::OptimiserConfig::keras(train::OptimiserKind::adam));
    train::FitOptions o;
    o.epochs = 2, o.batch_size = 64, o.ema = 0.99, o.ema_warmup = warmup, o.restore_best = false,
    o.patience = 0;
    train::fit(t, opt, train::Batch{x.data(), y.data(), y.size()}, nullptr, o);
    return t.weights().layers[1].arrays[0];
  };
  for (const bool warmup : {true, false}) {
    const double m1 = warmup ? 2.0 / 11 : 0.99, m2 = warmup ? 3.0 / 12 : 0.99;
    const auto got = averaged(warmup);
    double worst = 0, moved = 0;
    for (std::size_t i = 0; i < got.size(); ++i) {
      const double e1 = m1 * w[0][i] + (1 - m1) * w[1][i];
      const double e2 = m2 * e1 + (1 - m2) * w[2][i];
      worst = std::max(worst, std::abs(double(got[i]) - e2));
      moved = std::max(moved, std::abs(double(w[2][i]) - double(w[0][i])));
    }
    BOOST_TEST(worst < 1e-6, "warm-up " << warmup << ": " << worst);
    BOOST_TEST(moved > 1e-4); // the steps changed the weights: the average is no identity
  }
}

BOOST_AUTO_TEST_SUITE_END()
