#pragma once
/// \file
/// A real-to-complex FFT of fixed size with FFTW: plan and buffers made once in the constructor,
/// `execute` then runs on them without allocating (safe for a control loop).
#include "cacc/core/error.hpp"

#include <fftw3.h>

#include <cmath>
#include <complex>
#include <mutex>

namespace cacc::dsp {

class RealFft {
public:
  explicit RealFft(int n) : n_(n) {
    if (n < 2) throw Error("FFT size must be at least 2");
    in_ = static_cast<double*>(fftw_malloc(sizeof(double) * std::size_t(n)));
    out_ = static_cast<fftw_complex*>(fftw_malloc(sizeof(fftw_complex) * std::size_t(n / 2 + 1)));
    if (!in_ || !out_) {
      release();
      throw Error("cannot allocate FFT buffers");
    }
    {
      // FFTW's planner is not thread-safe; executing a plan is.
      static std::mutex planner;
      std::lock_guard lock(planner);
      plan_ = fftw_plan_dft_r2c_1d(n, in_, out_, FFTW_ESTIMATE);
    }
    if (!plan_) {
      release();
      throw Error("cannot plan an FFT of size " + std::to_string(n));
    }
  }
  RealFft(const RealFft&) = delete;
  RealFft& operator=(const RealFft&) = delete;
  ~RealFft() { release(); }

  int size() const noexcept { return n_; }
  double* input() noexcept { return in_; }
  /// Bin k of the last transform (k in [0, n / 2]).
  std::complex<double> output(int k) const noexcept { return {out_[k][0], out_[k][1]}; }
  /// |bin k|^2, with one explicit fused multiply-add: left to the compiler (-march with FMA,
  /// GCC's default -ffp-contract=fast), each inlined copy could round differently, and the same
  /// window would get PSDs that differ in the last bit depending on where it was computed.
  double power(int k) const noexcept {
    return std::fma(out_[k][0], out_[k][0], out_[k][1] * out_[k][1]);
  }
  void execute() noexcept { fftw_execute(plan_); }

private:
  void release() noexcept {
    if (plan_) fftw_destroy_plan(plan_);
    if (in_) fftw_free(in_);
    if (out_) fftw_free(out_);
    plan_ = nullptr, in_ = nullptr, out_ = nullptr;
  }
  int n_;
  double* in_ = nullptr;
  fftw_complex* out_ = nullptr;
  fftw_plan plan_ = nullptr;
};

} // namespace cacc::dsp
