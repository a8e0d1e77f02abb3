// cacc-bench: what a robotics engineer asks of the engine. Single thread, except the _2Threads
// batches (NetworkModel splitting a batch over two threads, timed in wall time). Each network
// benchmark reports achieved GFLOP/s (FLOPs counted from the shapes, as a direct convolution does
// them: the 3 x 3 layers that run as Winograd F(2 x 2, 3 x 3) do 2.25 x fewer multiply-adds, so a
// network of them can exceed BM_PeakFMA) and, for batch 1, latency percentiles against the 1 ms
// control-loop deadline; BM_PeakFMA measures this core's FMA peak so that %-of-peak reads off one
// run.
#include "cacc/inference.hpp"
#include "cacc/core/any_network.hpp"
#include "cacc/core/version.hpp"

#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <random>
#include <string_view>
#include <vector>

namespace {

template <class Seq>
void BM_Network(benchmark::State& state, std::size_t batch, int threads = 1) {
  auto net =
      std::make_unique<cacc::NetworkModel<Seq>>(cacc::Weights::random(Seq::topology(), 1), threads);
  std::vector<float> x(batch * Seq::input_shape::size), y(batch * Seq::output_shape::size);
  std::mt19937 g(2);
  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  for (auto& v : x) v = u(g);
  std::vector<double> us;
  us.reserve(1 << 16);
  for (auto _ : state) {
    const auto t0 = std::chrono::steady_clock::now();
    net->forward_batch(x, y);
    benchmark::DoNotOptimize(y.data());
    benchmark::ClobberMemory();
    us.push_back(
        std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - t0).count());
  }
  const double flops = Seq::flops() * double(batch);
  state.counters["GFLOP"] =
      benchmark::Counter(flops * 1e-9, benchmark::Counter::kIsIterationInvariantRate);
  state.counters["MFLOP/call"] = flops * 1e-6;
  std::sort(us.begin(), us.end());
  auto pct = [&](double p) { return us[std::min(us.size() - 1, std::size_t(p * us.size()))]; };
  state.counters["p50_us"] = pct(0.50);
  state.counters["p99_us"] = pct(0.99);
  state.counters["max_us"] = us.back();
  state.SetItemsProcessed(std::int64_t(state.iterations() * batch));
}

void BM_ThesisNet_Batch1(benchmark::State& s) { BM_Network<cacc::models::ThesisNet>(s, 1); }
void BM_ThesisNet_Batch32(benchmark::State& s) { BM_Network<cacc::models::ThesisNet>(s, 32); }
void BM_ThesisNet_Batch32_2Threads(benchmark::State& s) {
  BM_Network<cacc::models::ThesisNet>(s, 32, 2);
}
void BM_TunedNet_Batch1(benchmark::State& s) { BM_Network<cacc::models::TunedNet>(s, 1); }
void BM_TunedNet_Batch32(benchmark::State& s) { BM_Network<cacc::models::TunedNet>(s, 32); }
void BM_ProfileNet_Batch1(benchmark::State& s) { BM_Network<cacc::models::ProfileNet>(s, 1); }
void BM_ProfileNet_Batch32(benchmark::State& s) { BM_Network<cacc::models::ProfileNet>(s, 32); }
void BM_ProfileNet_Batch32_2Threads(benchmark::State& s) {
  BM_Network<cacc::models::ProfileNet>(s, 32, 2);
}
void BM_ProfileArmNet_Batch1(benchmark::State& s) { BM_Network<cacc::models::ProfileArmNet>(s, 1); }
void BM_ProfileArmDetrendNet_Batch1(benchmark::State& s) {
  BM_Network<cacc::models::ProfileArmDetrendNet>(s, 1);
}
BENCHMARK(BM_ThesisNet_Batch1)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_ThesisNet_Batch32)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_ThesisNet_Batch32_2Threads)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_TunedNet_Batch1)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_TunedNet_Batch32)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_ProfileNet_Batch1)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_ProfileNet_Batch32)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_ProfileNet_Batch32_2Threads)->Unit(benchmark::kMicrosecond)->UseRealTime();
BENCHMARK(BM_ProfileArmNet_Batch1)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_ProfileArmDetrendNet_Batch1)->Unit(benchmark::kMicrosecond);

/// Single-core FP32 FMA throughput: 24 independent vector accumulators (enough to cover the FMA
/// latency on two pipes), the widest vectors the build targets.
void BM_PeakFMA(benchmark::State& state) {
  using B = cacc::DefaultBackend::batch;
  constexpr int A = 24, Inner = 4096;
  B acc[A];
  for (int i = 0; i < A; ++i) acc[i] = B(1.0f + 1e-3f * i);
  const B a(0.999999f), b(1e-7f);
  for (auto _ : state) {
    for (int n = 0; n < Inner; ++n) {
#pragma GCC unroll 24
      for (int i = 0; i < A; ++i) acc[i] = xsimd::fma(acc[i], a, b);
    }
    for (int i = 0; i < A; ++i) benchmark::DoNotOptimize(acc[i]);
  }
  const double flops = 2.0 * A * B::size * Inner;
  state.counters["GFLOP"] =
      benchmark::Counter(flops * 1e-9, benchmark::Counter::kIsIterationInvariantRate);
  state.counters["lanes"] = double(B::size);
}
BENCHMARK(BM_PeakFMA)->Unit(benchmark::kMicrosecond);

} // namespace

// BENCHMARK_MAIN() exits 0 when --benchmark_filter is no regular expression or matches nothing
// (a typo ran no benchmark and looked like success). The library prints the reason in one line.
int main(int argc, char** argv) {
  // --version as every cacc program has it (Google Benchmark's flags are --benchmark_*)
  for (int i = 1; i < argc; ++i)
    if (std::string_view(argv[i]) == "--version") {
      std::printf("cacc %s\n", cacc::version);
      return 0;
    }
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  const std::size_t ran = benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return ran == 0 ? 1 : 0;
}
