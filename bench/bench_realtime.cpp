// The real-time loop: one 1 kHz tick of the streaming classifier with per-tick percentiles:
// ThesisNet classifying one of 7 joints a tick (round robin), ProfileNet all 7 joints every tick,
// ProfileArmNet (and ProfileArmDetrendNet) one window of the whole arm every tick, and the shipped
// models/default.h5's shape: an ensemble of five ProfileArmDetrendNets (a forward pass each).
// Weights are random: timing does not depend on their values.
#include "cacc/layers/layers.hpp"
#include "cacc/models/profile.hpp"
#include "cacc/models/thesis.hpp"
#include "cacc/realtime/stream.hpp"

#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <random>
#include <vector>

namespace {

template <class Clf, class Net>
void stream_tick(benchmark::State& state, int members = 1) {
  std::vector<cacc::Weights> w;
  for (int m = 0; m < members; ++m) w.push_back(cacc::Weights::random(Net::topology(), 1 + m));
  auto clf = std::make_unique<Clf>(std::span<const cacc::Weights>(w), cacc::rt::StreamConfig{});
  constexpr std::size_t J = Clf::joints;
  std::vector<double> tau(J * 1000);
  std::mt19937 g(2);
  std::normal_distribution<double> n(0, 0.1);
  for (auto& v : tau) v = n(g);
  for (int i = 0; i < 200; ++i)
    clf->push(std::span<const double, J>(tau.data() + std::size_t(i % 1000) * J, J));
  std::vector<double> us;
  us.reserve(1 << 20);
  std::size_t i = 0;
  for (auto _ : state) {
    const auto a = std::chrono::steady_clock::now();
    auto t = clf->push(std::span<const double, J>(tau.data() + (i++ % 1000) * J, J));
    benchmark::DoNotOptimize(t);
    const auto b = std::chrono::steady_clock::now();
    if (us.size() < us.capacity())
      us.push_back(std::chrono::duration<double, std::micro>(b - a).count());
  }
  std::sort(us.begin(), us.end());
  auto q = [&](double p) {
    return us.empty() ? 0.0 : us[std::min(us.size() - 1, std::size_t(p * double(us.size())))];
  };
  state.counters["p50_us"] = q(0.5);
  state.counters["p99_us"] = q(0.99);
  state.counters["p99.9_us"] = q(0.999);
  state.counters["max_us"] = us.empty() ? 0.0 : us.back();
}
void BM_StreamTick_ThesisNet_7Joints(benchmark::State& state) {
  using Net = cacc::models::ThesisNet;
  stream_tick<cacc::rt::StreamingClassifier<Net, cacc::dsp::repr::Thesis, 7>, Net>(state);
}
void BM_StreamTick_ProfileNet_7Joints_AllEveryTick(benchmark::State& state) {
  using Net = cacc::models::ProfileNet;
  stream_tick<cacc::rt::StreamingClassifier<Net, cacc::dsp::repr::Profile, 7, 7>, Net>(state);
}
void BM_StreamTick_ProfileArmNet_WholeArmEveryTick(benchmark::State& state) {
  using Net = cacc::models::ProfileArmNet;
  stream_tick<cacc::rt::StreamingClassifier<Net, cacc::dsp::repr::ProfileArm<7>, 7>, Net>(state);
}
void BM_StreamTick_ProfileArmDetrendNet_WholeArmEveryTick(benchmark::State& state) {
  using Net = cacc::models::ProfileArmDetrendNet;
  stream_tick<cacc::rt::StreamingClassifier<Net, cacc::dsp::repr::ProfileArmDetrend<7>, 7>, Net>(
      state);
}
void BM_StreamTick_ProfileArmDetrendNet_Ensemble5_WholeArmEveryTick(benchmark::State& state) {
  using Net = cacc::models::ProfileArmDetrendNet;
  stream_tick<cacc::rt::StreamingClassifier<Net, cacc::dsp::repr::ProfileArmDetrend<7>, 7>, Net>(
      state, 5);
}
/// An arm of 6 joints (a UR or Doosan arm's), two classes: a tick must cost no more than the
/// 7-joint one above (issue 46).
void BM_StreamTick_ProfileArmDetrend6x2Net_6Joints_WholeArmEveryTick(benchmark::State& state) {
  using Net = cacc::models::ProfileArmDetrend6x2Net;
  stream_tick<cacc::rt::StreamingClassifier<Net, cacc::dsp::repr::ProfileArmDetrend<6>, 6>, Net>(
      state);
}
BENCHMARK(BM_StreamTick_ProfileArmDetrend6x2Net_6Joints_WholeArmEveryTick)
    ->Unit(benchmark::kMicrosecond)
    ->MinTime(3.0);
BENCHMARK(BM_StreamTick_ThesisNet_7Joints)->Unit(benchmark::kMicrosecond)->MinTime(3.0);
BENCHMARK(BM_StreamTick_ProfileNet_7Joints_AllEveryTick)
    ->Unit(benchmark::kMicrosecond)
    ->MinTime(3.0);
BENCHMARK(BM_StreamTick_ProfileArmNet_WholeArmEveryTick)
    ->Unit(benchmark::kMicrosecond)
    ->MinTime(3.0);
BENCHMARK(BM_StreamTick_ProfileArmDetrendNet_WholeArmEveryTick)
    ->Unit(benchmark::kMicrosecond)
    ->MinTime(3.0);
BENCHMARK(BM_StreamTick_ProfileArmDetrendNet_Ensemble5_WholeArmEveryTick)
    ->Unit(benchmark::kMicrosecond)
    ->MinTime(3.0);

} // namespace
