// The data path: a torque window to the network's 32x32x3 input, one window per iteration, as
// the thesis's image would become it (PSD, colours, INTER_AREA, CLAHE), without drawing it.
#include "cacc/dsp/thesis_tensor.hpp"

#include <benchmark/benchmark.h>

#include <random>
#include <vector>

namespace {

void BM_SpectrogramTensor(benchmark::State& state) {
  cacc::dsp::ThesisTensor t;
  std::mt19937 g(1);
  std::normal_distribution<double> n(0.0, 1.0);
  std::vector<double> log(100000);
  for (auto& v : log) v = n(g);
  std::vector<float> out(t.size());
  std::size_t at = 0;
  for (auto _ : state) {
    t.compute(std::span<const double>(log.data() + at, 100), out.data());
    benchmark::DoNotOptimize(out.data());
    at = (at + 1) % (log.size() - 100); // a sliding window, stride 1 ms
  }
  state.counters["windows/s"] =
      benchmark::Counter(1.0, benchmark::Counter::kIsIterationInvariantRate);
}
BENCHMARK(BM_SpectrogramTensor)->Unit(benchmark::kMicrosecond);

} // namespace
