#pragma once
/// \file
/// A fixed pool of worker threads for training: `run(chunks, f)` calls f(0..chunks-1) across the
/// threads and waits. Work is split by chunk index, not taken from a queue, so results (and their
/// floating-point sums, reduced in chunk order by the caller) are the same for a thread count.
#include <condition_variable>
#include <functional>
#include <mutex>
#include <thread>
#include <vector>

namespace cacc::train {

class ThreadPool {
public:
  explicit ThreadPool(int threads) : threads_(threads < 1 ? 1 : threads) {
    for (int t = 1; t < threads_; ++t) workers_.emplace_back([this, t] { loop(t); });
  }
  ~ThreadPool() {
    {
      std::lock_guard lock(m_);
      stop_ = true;
    }
    cv_.notify_all();
    for (auto& w : workers_) w.join();
  }
  ThreadPool(const ThreadPool&) = delete;
  ThreadPool& operator=(const ThreadPool&) = delete;

  int threads() const noexcept { return threads_; }

  /// f(chunk) for chunk in [0, chunks): chunk c runs on thread c % threads.
  void run(int chunks, const std::function<void(int)>& f) {
    if (threads_ == 1 || chunks <= 1) {
      for (int c = 0; c < chunks; ++c) f(c);
      return;
    }
    {
      std::lock_guard lock(m_);
      job_ = &f, chunks_ = chunks, pending_ = threads_ - 1, ++generation_;
    }
    cv_.notify_all();
    for (int c = 0; c < chunks; c += threads_) f(c);
    std::unique_lock lock(m_);
    done_.wait(lock, [&] { return pending_ == 0; });
    job_ = nullptr;
  }

  /// Splits [0, n) into threads contiguous ranges: f(chunk, begin, end).
  void for_ranges(std::size_t n, const std::function<void(int, std::size_t, std::size_t)>& f) {
    const int k = int(std::min<std::size_t>(std::size_t(threads_), std::max<std::size_t>(n, 1)));
    run(k, [&](int c) {
      f(c, n * std::size_t(c) / std::size_t(k), n * std::size_t(c + 1) / std::size_t(k));
    });
  }

private:
  void loop(int t) {
    std::size_t seen = 0;
    while (true) {
      const std::function<void(int)>* job;
      int chunks;
      {
        std::unique_lock lock(m_);
        cv_.wait(lock, [&] { return stop_ || generation_ != seen; });
        if (stop_) return;
        seen = generation_, job = job_, chunks = chunks_;
      }
      for (int c = t; c < chunks; c += threads_) (*job)(c);
      {
        std::lock_guard lock(m_);
        --pending_;
      }
      done_.notify_one();
    }
  }
  int threads_;
  std::vector<std::thread> workers_;
  std::mutex m_;
  std::condition_variable cv_, done_;
  const std::function<void(int)>* job_ = nullptr;
  int chunks_ = 0, pending_ = 0;
  std::size_t generation_ = 0;
  bool stop_ = false;
};

} // namespace cacc::train
