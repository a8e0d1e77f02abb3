#pragma once
/// \file
/// Strict number parsing for what files say (model metadata, dataset attributes): the whole text
/// must be the number, and a real number must be finite. std::stoi("8abc") is 8 and atoi("abc")
/// is 0; a model that says either must fail to load instead.
#include "cacc/core/error.hpp"

#include <charconv>
#include <cmath>
#include <optional>
#include <string>
#include <string_view>
#include <system_error>

namespace cacc {

/// The integer `text` is, if the whole text is one and it fits T; otherwise nothing.
template <class T>
std::optional<T> integer_of(std::string_view text) noexcept {
  T v{};
  const char* end = text.data() + text.size();
  const auto [p, ec] = std::from_chars(text.data(), end, v);
  if (ec != std::errc() || p != end || text.empty()) return std::nullopt;
  return v;
}

/// The integer `text` is; otherwise throws "<what>: '<text>' is not an integer".
inline long long parse_integer(const std::string& text, const std::string& what) {
  if (const auto v = integer_of<long long>(text)) return *v;
  throw Error(what + ": '" + text + "' is not an integer");
}

/// The finite real number `text` is; otherwise throws "<what>: '<text>' is not a finite number".
inline double parse_real(const std::string& text, const std::string& what) {
  double v = 0;
  const char* end = text.data() + text.size();
  const auto [p, ec] = std::from_chars(text.data(), end, v);
  if (ec != std::errc() || p != end || text.empty() || !std::isfinite(v))
    throw Error(what + ": '" + text + "' is not a finite number");
  return v;
}

} // namespace cacc
