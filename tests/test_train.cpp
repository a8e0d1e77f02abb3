// The training engine: gradients against central finite differences for every layer (double
// precision), against PyTorch for the thesis net on a fixed batch, optimiser steps against PyTorch.
#define BOOST_TEST_MODULE train
#include "cacc/core/network.hpp"
#include "cacc/data/windows.hpp"
#include "cacc/dsp/representation.hpp"
#include "cacc/io/model_file.hpp"
#include "cacc/layers/layers.hpp"
#include "cacc/models/profile.hpp"
#include "cacc/models/thesis.hpp"
#include "cacc/sim/simulator.hpp"
#include "cacc/train.hpp"
#include "cacc/train/memory.hpp"
#include "common/files.hpp"

#include <boost/test/unit_test.hpp>

#include <malloc.h>

#include <algorithm>
#include <filesystem>
#include <thread>

#include <cmath>
#include <unistd.h>

using namespace cacc;

namespace {

using test::fixture;

/// Perturbs every entry of a few parameters (or a sample of a large one) and the input, and
/// compares the analytic gradient with (L(v + h) - L(v - h)) / 2h.
template <class Seq>
void check_gradients(int n, std::uint64_t seed, double label_smoothing = 0) {
  train::Trainer<Seq, double> t(2, seed);
  t.set_label_smoothing(label_smoothing);
  Rng r(seed);
  for (auto& p : t.parameters())
    for (auto& v : *p.value) v = p.grad ? r.uniform(-0.6, 0.6) + (v == 1.0 ? 1.0 : 0.0) : v;
  std::vector<double> x(std::size_t(n) * Seq::input_shape::size);
  for (auto& v : x) v = r.uniform(-1, 1);
  std::vector<std::uint8_t> y(static_cast<std::size_t>(n));
  for (auto& v : y) v = std::uint8_t(r.integer(0, int(Seq::output_shape::size) - 1));
  const std::vector<double> cw = {1.0, 2.0, 0.5, 1.5, 1.0};
  auto loss_at = [&](const std::vector<double>& in) {
    t.reseed(99); // the same dropout masks every time
    t.forward(in.data(), n, true);
    return t.backward(y.data(), cw, true);
  };
  t.reseed(99);
  t.forward(x.data(), n, true);
  t.backward(y.data(), cw);
  std::vector<Buffer<double>> analytic;
  for (auto& p : t.parameters()) analytic.push_back(p.grad ? *p.grad : Buffer<double>{});
  const Buffer<double> dx = t.input_grad();
  const double h = 1e-6;
  auto close = [](double a, double b) { return std::abs(a - b) <= 1e-6 + 1e-5 * std::abs(b); };
  auto params = t.parameters();
  int checked = 0;
  for (std::size_t k = 0; k < params.size(); ++k) {
    if (!params[k].grad) continue;
    auto& v = *params[k].value;
    const std::size_t step = std::max<std::size_t>(1, v.size() / 40);
    for (std::size_t i = 0; i < v.size(); i += step) {
      const double keep = v[i];
      v[i] = keep + h;
      const double lp = loss_at(x);
      v[i] = keep - h;
      const double lm = loss_at(x);
      v[i] = keep;
      const double fd = (lp - lm) / (2 * h);
      BOOST_TEST(close(analytic[k][i], fd), "layer " << params[k].layer << " param " << k << "["
                                                     << i << "]: " << analytic[k][i] << " vs "
                                                     << fd);
      ++checked;
    }
  }
  auto xi = x;
  for (std::size_t i = 0; i < x.size(); i += std::max<std::size_t>(1, x.size() / 40)) {
    xi[i] = x[i] + h;
    const double lp = loss_at(xi);
    xi[i] = x[i] - h;
    const double lm = loss_at(xi);
    xi[i] = x[i];
    BOOST_TEST(close(dx[i], (lp - lm) / (2 * h)), "input[" << i << "]");
  }
  BOOST_TEST(checked > 20);
}

} // namespace

BOOST_AUTO_TEST_SUITE(gradients)

BOOST_AUTO_TEST_CASE(every_layer_against_finite_differences) {
  using A = Sequential<Input<5, 4, 2>, Conv2D<3, 3, Act::relu>, BatchNorm, MaxPool2D<2>,
                       Dropout<0.3f>, Flatten, Dense<4, Act::relu>, BatchNorm, Dense<3>, Softmax>;
  check_gradients<A>(6, 1);
  using B =
      Sequential<Input<4, 4, 1>, Conv2D<2, 5>, ReLU, Conv2D<3, 1>, Flatten, Dense<5>, Softmax>;
  check_gradients<B>(3, 2);
  using C = Sequential<Input<7, 5, 3>, Conv2D<4, 3>, MaxPool2D<3>, Flatten, Dense<3>, Softmax>;
  check_gradients<C>(4, 3);
  // The 1-D layers: odd widths, a pool that drops the last bin, global mean and max.
  using D = Sequential<Input<1, 13, 2>, Conv1D<3, 5, Act::relu>, BatchNorm, MaxPool1D<2>,
                       Conv1D<4, 3>, GlobalAvgMaxPool, Dense<3>, Softmax>;
  check_gradients<D>(5, 4);
  using E = Sequential<Input<3, 4, 2>, Conv2D<3, 3>, GlobalMaxPool, Dense<3>, Softmax>;
  check_gradients<E>(3, 5);
  using F = Sequential<Input<1, 7, 3>, Conv1D<4, 1>, GlobalAveragePool, Dense<3>, Softmax>;
  check_gradients<F>(3, 6);
}

// set_dropout: the rate every Dropout layer uses in training, counted on a big batch, and kept
// values scaled by 1 / (1 - rate) exactly.
BOOST_AUTO_TEST_CASE(dropout_rate_is_a_run_time_setting) {
  using N = Sequential<Input<1, 1, 400>, Dropout<0.5f>, Flatten, Dense<3>, Softmax>;
  train::Trainer<N, double> t(1, 7);
  const int n = 50;
  std::vector<double> x(std::size_t(n) * 400, 1.0);
  auto share_and_kept = [&](double set, double rate) {
    t.set_dropout(set);
    t.forward(x.data(), n, true);
    const auto& a = t.activation(1); // the Dropout's output
    std::size_t zeros = 0;
    bool kept_ok = true;
    for (double v : a) {
      zeros += v == 0.0;
      kept_ok = kept_ok && (v == 0.0 || std::abs(v - 1.0 / (1.0 - rate)) < 1e-12);
    }
    BOOST_TEST(kept_ok);
    return double(zeros) / double(a.size());
  };
  BOOST_TEST(std::abs(share_and_kept(0.2, 0.2) - 0.2) < 0.01); // 20 000 draws: sd 0.003
  BOOST_TEST(std::abs(share_and_kept(0.6, 0.6) - 0.6) < 0.01);
  BOOST_TEST(std::abs(share_and_kept(-1, 0.5) - 0.5) < 0.01); // back to the layer's own
  BOOST_TEST(share_and_kept(0.0, 0.0) == 0.0);
  BOOST_CHECK_THROW(t.set_dropout(1.0), Error);
}

BOOST_AUTO_TEST_CASE(label_smoothing_against_finite_differences_and_by_hand) {
  using A =
      Sequential<Input<4, 4, 2>, Conv2D<3, 3, Act::relu>, BatchNorm, Flatten, Dense<4>, Softmax>;
  check_gradients<A>(5, 4, 0.1);
  // One sample, p = softmax(0, log 3) = (1/4, 3/4), label 1, smoothing 0.2 over 2 classes:
  // targets (0.1, 0.9), loss = -(0.1 log 1/4 + 0.9 log 3/4).
  using S = Sequential<Input<1, 1, 2>, Flatten, Softmax>;
  train::Trainer<S, double> t(1, 1);
  t.set_label_smoothing(0.2);
  const double x[2] = {0.0, std::log(3.0)};
  const std::uint8_t y = 1;
  t.forward(x, 1, false);
  const double want = -(0.1 * std::log(0.25) + 0.9 * std::log(0.75));
  BOOST_TEST(std::abs(t.backward(&y) - want) < 1e-12);
  // d loss / d logits = p - target.
  BOOST_TEST(std::abs(t.input_grad()[0] - (0.25 - 0.1)) < 1e-12);
  BOOST_TEST(std::abs(t.input_grad()[1] - (0.75 - 0.9)) < 1e-12);
}

/// Loss, gradients and moving statistics of a net on PyTorch's fixed batch (float64);
/// `tol` is relative to each array's largest gradient.
template <class Net, class T>
void against_pytorch(const std::string& name, double tol, int arrays) {
  const auto model = io::load_model(fixture("train_" + name + ".model.h5"), Net::topology());
  h5::File f = h5::File::open(fixture("train_" + name + ".grad.h5"));
  const auto x = h5::read_array<T>(f.id(), "x", f.path());
  const auto y64 = h5::read_array<std::int64_t>(f.id(), "y", f.path());
  const auto cw = h5::read_array<T>(f.id(), "class_weight", f.path());
  const double want_loss = h5::read_array<double>(f.id(), "loss", f.path()).data.at(0);
  std::vector<std::uint8_t> y(y64.data.begin(), y64.data.end());
  const int n = int(y.size());

  train::Trainer<Net, T> t(2, 1);
  t.set_weights(model.weights);
  t.forward(x.data.data(), n, true, /*dropout=*/false);
  const double loss = t.backward(y.data(), cw.data);
  BOOST_TEST(std::abs(loss - want_loss) <= tol * want_loss, loss << " vs " << want_loss);

  const auto topo = Net::topology();
  auto params = t.parameters();
  std::size_t k = 0;
  int compared = 0;
  for (std::size_t i = 0; i < topo.layers.size(); ++i)
    for (const auto& spec : topo.layers[i].params) {
      auto& p = params[k++];
      const std::string g = topo.group_name(i);
      const auto want = h5::read_array<double>(
          f.id(), (p.grad ? "grad/" : "running/") + g + "/" + spec.name, f.path());
      const auto& got = p.grad ? *p.grad : *p.value;
      BOOST_TEST_REQUIRE(want.data.size() == got.size());
      double scale = 0, worst = 0;
      for (double v : want.data) scale = std::max(scale, std::abs(v));
      for (std::size_t j = 0; j < got.size(); ++j)
        worst = std::max(worst, std::abs(double(got[j]) - want.data[j]));
      BOOST_TEST(worst <= tol * scale + 1e-12,
                 g << " " << spec.name << ": worst " << worst << " of " << scale);
      compared += p.grad != nullptr;
    }
  BOOST_TEST(compared == arrays);
}

BOOST_AUTO_TEST_CASE(thesis_net_against_pytorch_double) {
  against_pytorch<models::ThesisNet, double>("thesis_net", 1e-9, 30);
}

// float32 against the float64 reference: 1.1e-5 of each array's scale measured.
BOOST_AUTO_TEST_CASE(thesis_net_against_pytorch_float) {
  against_pytorch<models::ThesisNet, float>("thesis_net", 5e-5, 30);
}

BOOST_AUTO_TEST_CASE(profile_net_against_pytorch_double) {
  against_pytorch<models::ProfileNet, double>("profile_net", 1e-9, 12);
}
BOOST_AUTO_TEST_CASE(profile_net_against_pytorch_float) {
  against_pytorch<models::ProfileNet, float>("profile_net", 5e-5, 12);
}

BOOST_AUTO_TEST_CASE(deterministic_for_seed_and_threads) {
  using Net = Sequential<Input<8, 8, 3>, Conv2D<8, 3, Act::relu>, BatchNorm, MaxPool2D<2>,
                         Dropout<0.5f>, Flatten, Dense<3>, Softmax>;
  auto grads = [](int threads) {
    train::Trainer<Net, float> t(threads, 7);
    Rng r(1);
    std::vector<float> x(16 * 192);
    for (auto& v : x) v = float(r.uniform());
    std::vector<std::uint8_t> y(16, 1);
    t.forward(x.data(), 16, true);
    t.backward(y.data());
    std::vector<float> all;
    for (auto& p : t.parameters())
      if (p.grad) all.insert(all.end(), p.grad->begin(), p.grad->end());
    return all;
  };
  BOOST_TEST(grads(2) == grads(2));
  BOOST_TEST(grads(1) == grads(1));
}

// Vectorised loops over a buffer peel as many scalars as its address asks for, so a float sum's
// order, and its rounding, can follow where the allocator put the buffers (two training threads,
// allocator arenas). Blocks allocated beforehand move the trainer's buffers; the numbers of a few
// training steps must stay the same to the bit.
BOOST_AUTO_TEST_CASE(the_same_wherever_its_buffers_are) {
  using Net = models::ThesisNet;
  constexpr int n = 32;
  auto train_steps = [](std::size_t shift) {
    std::vector<std::unique_ptr<char[]>> junk; // lives until the trainer is gone
    for (std::size_t k = 0; k < shift; ++k) junk.emplace_back(new char[8 + 16 * (k % 4)]);
    train::Trainer<Net, float> t(2, 7);
    train::OptimiserConfig c = train::OptimiserConfig::keras(train::OptimiserKind::rmsprop);
    c.learning_rate = 0.1;
    train::Optimiser<float> opt(c);
    Rng r(1);
    std::vector<float> x(n * Net::input_shape::size);
    for (auto& v : x) v = float(r.uniform());
    std::vector<std::uint8_t> y(n);
    for (auto& v : y) v = std::uint8_t(r.integer(0, 2));
    std::vector<float> losses;
    for (int step = 0; step < 3; ++step) {
      t.forward(x.data(), n, true);
      losses.push_back(float(t.backward(y.data())));
      opt.step(t.parameters());
    }
    for (auto& p : t.parameters()) losses.insert(losses.end(), p.value->begin(), p.value->end());
    return losses;
  };
  const auto ref = train_steps(0);
  BOOST_TEST(train_steps(3) == ref);
#ifndef CACC_SANITIZED // (under ASan the allocator is ASan's: no glibc arenas to vary)
  BOOST_TEST(train_steps(1) == ref);
  // the trainer's threads allocating from the main arena, not their own (as MALLOC_ARENA_MAX=1)
  mallopt(M_ARENA_MAX, 1);
  for (std::size_t shift : {0, 3}) BOOST_TEST(train_steps(shift) == ref, shift);
  mallopt(M_ARENA_MAX, 8 * int(std::thread::hardware_concurrency()));
#endif
}

BOOST_AUTO_TEST_SUITE_END()

BOOST_AUTO_TEST_SUITE(memory)

// An evaluation forward keeps no im2col columns; a backward after it builds them again: its
// gradients are those of a training forward (no BatchNorm or Dropout here, so the modes agree).
BOOST_AUTO_TEST_CASE(backward_after_an_evaluation_forward_is_the_training_one) {
  using Net = Sequential<Input<6, 6, 2>, Conv2D<4, 3, Act::relu>, MaxPool2D<2>,
                         Conv2D<3, 3, Act::relu>, Flatten, Dense<3>, Softmax>;
  auto grads = [](bool training) {
    train::Trainer<Net, double> t(2, 5);
    Rng r(3);
    std::vector<double> x(5 * 72);
    for (auto& v : x) v = r.uniform(-1, 1);
    const std::uint8_t y[5] = {0, 1, 2, 1, 0};
    t.forward(x.data(), 5, training);
    const double loss = t.backward(y);
    std::vector<double> all{loss};
    for (auto& p : t.parameters()) all.insert(all.end(), p.grad->begin(), p.grad->end());
    all.insert(all.end(), t.input_grad().begin(), t.input_grad().end());
    return all;
  };
  const auto train_mode = grads(true), eval_mode = grads(false);
  BOOST_TEST_REQUIRE(train_mode.size() == eval_mode.size());
  for (std::size_t i = 0; i < train_mode.size(); ++i)
    BOOST_TEST(std::abs(train_mode[i] - eval_mode[i]) <= 1e-15 * (1 + std::abs(train_mode[i])));
}

#ifndef CACC_SANITIZED // ASan's allocator is not glibc's: mallinfo2 says nothing there
/// Bytes glibc's allocator has handed out and not had back (every arena, mmapped blocks included).
std::size_t allocated_bytes() {
  const struct mallinfo2 m = mallinfo2();
  return m.uordblks + m.hblkhd;
}

// The estimate cacc-train and cacc-tune schedule by, against what the allocator hands out to a
// ThesisNet trainer: per sample (the difference of two batch sizes), and in all after a training
// step and an evaluation pass.
BOOST_AUTO_TEST_CASE(the_estimate_is_what_the_trainer_allocates) {
  using Net = models::ThesisNet;
  const auto est = train::training_memory(Net::topology());
  auto used = [](int batch) {
    const std::size_t before = allocated_bytes();
    train::Trainer<Net, float> t(2, 7);
    Rng r(1);
    std::vector<float> x(std::size_t(batch) * Net::input_shape::size);
    for (auto& v : x) v = float(r.uniform());
    std::vector<std::uint8_t> y(std::size_t(batch), 1);
    const std::size_t input = allocated_bytes();
    t.forward(x.data(), batch, true);
    t.backward(y.data());
    t.forward(x.data(), batch, false); // the evaluation forward's buffers come on top
    return allocated_bytes() - input + (input - before - x.size() * sizeof(float));
  };
  const double b8 = double(used(8)), b24 = double(used(24));
  const double per_sample = (b24 - b8) / 16;
  BOOST_TEST_MESSAGE("per sample: measured " << per_sample << " B, estimated " << est.per_sample);
  BOOST_TEST(std::abs(per_sample - double(est.per_sample)) <= 0.1 * double(est.per_sample));
  // the trainer's part of the fixed state: weights and gradients (Adam's moments and the kept
  // weights live in fit())
  const double trainer8 = double(est.per_sample * 8 + est.per_thread * 2) +
                          double(Net::topology().parameters() * 2 * sizeof(float));
  BOOST_TEST_MESSAGE("batch 8: measured " << b8 << " B, estimated " << trainer8);
  BOOST_TEST(std::abs(b8 - trainer8) <= 0.15 * trainer8);
}
#endif

BOOST_AUTO_TEST_CASE(memory_in_words) {
  BOOST_TEST(train::memory_text(1.62e9) == "1.6 GB");
  BOOST_TEST(train::memory_text(4.2e8) == "420 MB");
}

BOOST_AUTO_TEST_SUITE_END()
