#pragma once
/// \file
/// A small, portable random source for simulation, splits and training (xoshiro256** seeded by
/// splitmix64; Box-Muller normals), so a simulated log is the same for a seed on every standard
/// library, not only on this one.
#include <array>
#include <cmath>
#include <cstdint>
#include <numbers>

namespace cacc {

class Rng {
public:
  explicit Rng(std::uint64_t seed) {
    for (auto& s : s_) {
      seed += 0x9e3779b97f4a7c15ull;
      std::uint64_t z = seed;
      z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
      z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
      s = z ^ (z >> 31);
    }
  }
  /// The whole state, to checkpoint and restore a run exactly.
  std::array<std::uint64_t, 4> state() const noexcept { return {s_[0], s_[1], s_[2], s_[3]}; }
  void set_state(const std::array<std::uint64_t, 4>& s) noexcept {
    for (int i = 0; i < 4; ++i) s_[i] = s[std::size_t(i)];
    has_spare_ = false;
  }
  std::uint64_t next() noexcept {
    const std::uint64_t r = rotl(s_[1] * 5, 7) * 9, t = s_[1] << 17;
    s_[2] ^= s_[0], s_[3] ^= s_[1], s_[1] ^= s_[2], s_[0] ^= s_[3], s_[2] ^= t;
    s_[3] = rotl(s_[3], 45);
    return r;
  }
  /// Uniform in [0, 1).
  double uniform() noexcept { return double(next() >> 11) * 0x1.0p-53; }
  double uniform(double lo, double hi) noexcept { return lo + (hi - lo) * uniform(); }
  /// Uniform integer in [lo, hi].
  int integer(int lo, int hi) noexcept { return lo + int(uniform() * (hi - lo + 1)); }
  bool chance(double p) noexcept { return uniform() < p; }
  double sign() noexcept { return chance(0.5) ? 1.0 : -1.0; }
  double normal() noexcept {
    if (has_spare_) return has_spare_ = false, spare_;
    const double u = 1.0 - uniform(), v = uniform();
    const double r = std::sqrt(-2.0 * std::log(u));
    spare_ = r * std::sin(2 * std::numbers::pi * v), has_spare_ = true;
    return r * std::cos(2 * std::numbers::pi * v);
  }

private:
  static std::uint64_t rotl(std::uint64_t x, int k) noexcept { return (x << k) | (x >> (64 - k)); }
  std::uint64_t s_[4];
  double spare_ = 0;
  bool has_spare_ = false;
};

} // namespace cacc
