// Training throughput: one mini-batch step (forward, loss, backward, Adam) of the thesis net.
#include "cacc/models/thesis.hpp"
#include "cacc/train.hpp"

#include <benchmark/benchmark.h>

namespace {

template <class Seq>
void BM_Train(benchmark::State& state, int batch, int threads) {
  cacc::train::Trainer<Seq, float> t(threads, 1);
  cacc::train::Optimiser<float> opt(
      cacc::train::OptimiserConfig::keras(cacc::train::OptimiserKind::adam));
  cacc::Rng r(2);
  std::vector<float> x(std::size_t(batch) * Seq::input_shape::size);
  for (auto& v : x) v = float(r.uniform());
  std::vector<std::uint8_t> y(static_cast<std::size_t>(batch));
  for (auto& v : y) v = std::uint8_t(r.integer(0, 2));
  const auto params = t.parameters();
  for (int warm = 0; warm < 2; ++warm) { // first touch of the batch buffers is not training
    t.forward(x.data(), batch, true);
    t.backward(y.data());
  }
  for (auto _ : state) {
    t.forward(x.data(), batch, true);
    benchmark::DoNotOptimize(t.backward(y.data()));
    opt.step(params);
  }
  state.counters["images/s"] =
      benchmark::Counter(double(batch), benchmark::Counter::kIsIterationInvariantRate);
}

void BM_ThesisNet_Train_Batch32_2Threads(benchmark::State& s) {
  BM_Train<cacc::models::ThesisNet>(s, 32, 2);
}
void BM_ThesisNet_Train_Batch32_1Thread(benchmark::State& s) {
  BM_Train<cacc::models::ThesisNet>(s, 32, 1);
}
BENCHMARK(BM_ThesisNet_Train_Batch32_2Threads)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->MinTime(2);
BENCHMARK(BM_ThesisNet_Train_Batch32_1Thread)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->MinTime(2);

} // namespace
