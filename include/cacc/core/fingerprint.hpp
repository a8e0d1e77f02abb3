#pragma once
/// \file
/// FNV-1a, 64 bits: a fingerprint that is the same across runs, builds and machines (std::hash
/// is neither), for cache keys and for what a checkpoint must match. Not a cryptographic hash:
/// where a collision would matter the full key is compared too (data::InputCache does).
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <string>
#include <string_view>

namespace cacc {

struct Fnv1a {
  std::uint64_t h = 1469598103934665603ull;

  /// Mixes raw bytes in, nothing between them.
  void add_bytes(const void* p, std::size_t n) noexcept {
    const auto* b = static_cast<const unsigned char*>(p);
    for (std::size_t i = 0; i < n; ++i) h = (h ^ b[i]) * 1099511628211ull;
  }
  /// Mixes a string in and then a separator byte (0xff, which UTF-8 text never holds), so that
  /// "ab" + "c" and "a" + "bc" differ.
  void add(std::string_view s) noexcept {
    add_bytes(s.data(), s.size());
    h = (h ^ 0xffu) * 1099511628211ull;
  }
  /// 16 lower-case hex digits.
  std::string hex() const {
    char b[17];
    std::snprintf(b, sizeof b, "%016llx", static_cast<unsigned long long>(h));
    return b;
  }
};

} // namespace cacc
