#pragma once
/// \file
/// A fixed-shape, channels-last tensor: dimensions are template parameters, storage is an aligned
/// member array (no heap), so a tensor of a network's input or output shape costs nothing to pass.
#include "cacc/core/shape.hpp"

#include <array>
#include <cstddef>
#include <span>

namespace cacc {

template <class S>
struct Tensor {
  using shape = S;
  static constexpr std::size_t size = S::size;
  alignas(64) std::array<float, S::size> data{};

  constexpr float& operator()(int y, int x, int c) noexcept {
    return data[(std::size_t(y) * S::w + x) * S::c + c];
  }
  constexpr float operator()(int y, int x, int c) const noexcept {
    return data[(std::size_t(y) * S::w + x) * S::c + c];
  }
  constexpr float& operator[](std::size_t i) noexcept { return data[i]; }
  constexpr float operator[](std::size_t i) const noexcept { return data[i]; }
  std::span<float, S::size> span() noexcept { return data; }
  std::span<const float, S::size> span() const noexcept { return data; }
};

} // namespace cacc
