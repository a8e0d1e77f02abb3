#pragma once
/// \file
/// A fixed set of worker threads for batch inference: `run(fn, ctx)` calls fn(ctx, t) for every
/// t in [0, threads()) - t = 0 on the calling thread - and returns when all have returned.
///
/// Hand-written on std::thread and C++20 atomic wait/notify rather than OpenMP (which would put
/// -fopenmp on every consumer of cacc::core) or train::ThreadPool (a mutex and a std::function per
/// call): after construction `run` is noexcept, allocates nothing and takes no lock; idle workers
/// sleep in the kernel (futex), they do not spin. One caller at a time.
#include <atomic>
#include <cstdint>
#include <thread>
#include <vector>

namespace cacc {

class WorkerPool {
public:
  using Task = void (*)(void* ctx, int thread) noexcept;

  /// threads - 1 workers are started (the caller is thread 0); threads < 1 counts as 1.
  explicit WorkerPool(int threads) : threads_(threads < 1 ? 1 : threads) {
    workers_.reserve(std::size_t(threads_ - 1));
    for (int t = 1; t < threads_; ++t) workers_.emplace_back([this, t] { loop(t); });
  }
  ~WorkerPool() {
    stop_.store(true, std::memory_order_relaxed);
    generation_.fetch_add(1, std::memory_order_release);
    generation_.notify_all();
    for (auto& w : workers_) w.join();
  }
  WorkerPool(const WorkerPool&) = delete;
  WorkerPool& operator=(const WorkerPool&) = delete;

  int threads() const noexcept { return threads_; }

  /// fn(ctx, t) for t = 0 .. threads() - 1, each on its own thread; returns when all are done.
  void run(Task fn, void* ctx) noexcept {
    if (threads_ == 1) return fn(ctx, 0);
    task_ = fn, ctx_ = ctx;
    pending_.store(threads_ - 1, std::memory_order_relaxed);
    generation_.fetch_add(1, std::memory_order_release); // publishes task_ and ctx_
    generation_.notify_all();
    fn(ctx, 0);
    for (int p = pending_.load(std::memory_order_acquire); p != 0;
         p = pending_.load(std::memory_order_acquire))
      pending_.wait(p, std::memory_order_acquire);
  }

private:
  void loop(int t) noexcept {
    std::uint32_t seen = 0;
    while (true) {
      generation_.wait(seen, std::memory_order_acquire);
      seen = generation_.load(std::memory_order_acquire);
      if (stop_.load(std::memory_order_relaxed)) return;
      task_(ctx_, t);
      if (pending_.fetch_sub(1, std::memory_order_acq_rel) == 1) pending_.notify_one();
    }
  }

  int threads_;
  Task task_ = nullptr;
  void* ctx_ = nullptr;
  std::atomic<std::uint32_t> generation_{0};
  std::atomic<int> pending_{0};
  std::atomic<bool> stop_{false};
  std::vector<std::thread> workers_;
};

} // namespace cacc
