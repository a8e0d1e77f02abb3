#pragma once
/// \file
/// The debounced arm state of the real-time loop, apart from what classifies the joints (the
/// streaming CNN, or the observer threshold baseline it is compared with).
///
/// Per class c above No Contact: a joint confirms c after `confirm[c]` consecutive classifications
/// of class >= c; the arm state rises at once to the highest class any joint confirms, and falls
/// only after `hold_ticks` ticks without a confirmation of it. Classes above 2 count as 2.
///
/// Real-time: every member is noexcept, fixed-size and allocation-free.
#include <array>
#include <cstdint>

namespace cacc::rt {

struct DebounceConfig {
  /// Consecutive classifications of one joint that confirm Contact (index 1) and Collision (2).
  std::array<int, 3> confirm{1, 3, 2};
  int hold_ticks = 100; ///< ticks a confirmed state is held after its last confirmation
};

/// The most joints a loop of cacc's takes (a Debouncer<max_joints> serves any arm up to it).
inline constexpr int max_joints = 16;

template <int J>
class Debouncer {
public:
  explicit Debouncer(DebounceConfig c = {}) noexcept : cfg_(c) {}

  /// Joint j was classified as class c on tick `tick`.
  void classified(int j, int c, std::int64_t tick) noexcept {
    if (c > 2) c = 2;
    for (int k = 1; k < 3; ++k) {
      int& run = run_[std::size_t(j)][std::size_t(k)];
      run = c >= k ? run + 1 : 0;
      if (run >= cfg_.confirm[std::size_t(k)]) confirmed_at_[std::size_t(k)] = tick;
    }
  }

  /// The arm state at the end of tick `tick` (call once per tick, after its classifications).
  int update(std::int64_t tick) noexcept {
    int s = 0;
    for (int k = 2; k >= 1 && s == 0; --k)
      if (confirmed_at_[std::size_t(k)] >= 0 &&
          tick - confirmed_at_[std::size_t(k)] < std::int64_t(cfg_.hold_ticks))
        s = k;
    return state_ = s;
  }

  int state() const noexcept { return state_; }
  const DebounceConfig& config() const noexcept { return cfg_; }

private:
  DebounceConfig cfg_;
  std::array<std::array<int, 3>, J> run_{};
  std::array<std::int64_t, 3> confirmed_at_{-1, -1, -1};
  int state_ = 0;
};

} // namespace cacc::rt
