#pragma once
/// \file
/// Kernel policies. A Network is compiled for one of them; tests run both side by side.
#include <xsimd/xsimd.hpp>

namespace cacc {

/// Plain loops: the reference every SIMD kernel is tested against.
struct Scalar {
  static constexpr int lanes = 1;
  static constexpr int registers = 16;
};

/// xsimd kernels for one instruction set (the best one the compiler targets by default).
template <class Arch = xsimd::default_arch>
struct Simd {
  using arch = Arch;
  using batch = xsimd::batch<float, Arch>;
  static constexpr int lanes = int(batch::size);
  /// Vector registers the register-blocked kernels may plan with.
  static constexpr int registers = lanes >= 16 ? 32 : 16;
};

using DefaultBackend = Simd<>;

} // namespace cacc
