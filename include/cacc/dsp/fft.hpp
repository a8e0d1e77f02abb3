#pragma once
/// \file
/// A real-to-complex FFT of fixed size: plan and buffers made once in the constructor, `execute`
/// then runs on them without allocating (safe for a control loop). Two backends with the same
/// interface: FFTW (`FftwRealFft`, GPL-2+; not in a KissFFT build) and KissFFT's header-only C++
/// template in double precision (`KissRealFft`, BSD-3-Clause, Debian's libkissfft-dev; wherever
/// its header is installed). `RealFft` is FFTW's unless the build chose KissFFT (CMake
/// `-DCACC_FFT=kissfft`, which defines CACC_FFT_KISSFFT): a control loop that must not link GPL
/// code takes that one. test_dsp runs matplotlib's PSDs through both.
#include "cacc/core/error.hpp"

#ifndef CACC_FFT_KISSFFT // FFTW's header alone would not do: the build must link FFTW too
#include <fftw3.h>
#define CACC_HAVE_FFTW 1
#endif
#if __has_include(<kissfft/kissfft.hh>)
#include <kissfft/kissfft.hh>
#define CACC_HAVE_KISSFFT 1
#endif

#include <cmath>
#include <complex>
#include <mutex>
#include <string>
#include <vector>

namespace cacc::dsp {

/// |z|^2 with one explicit fused multiply-add: left to the compiler (-march with FMA, GCC's
/// default -ffp-contract=fast), each inlined copy could round differently, and the same window
/// would get PSDs that differ in the last bit depending on where it was computed.
inline double power_of(double re, double im) noexcept { return std::fma(re, re, im * im); }

#ifdef CACC_HAVE_FFTW
class FftwRealFft {
public:
  explicit FftwRealFft(int n) : n_(n) {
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
  FftwRealFft(const FftwRealFft&) = delete;
  FftwRealFft& operator=(const FftwRealFft&) = delete;
  ~FftwRealFft() { release(); }

  int size() const noexcept { return n_; }
  double* input() noexcept { return in_; }
  /// Bin k of the last transform (k in [0, n / 2]).
  std::complex<double> output(int k) const noexcept { return {out_[k][0], out_[k][1]}; }
  /// |bin k|^2 (power_of).
  double power(int k) const noexcept { return power_of(out_[k][0], out_[k][1]); }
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
#endif

#ifdef CACC_HAVE_KISSFFT
/// KissFFT's real transform: an n-point real FFT as an n/2-point complex one (n even). Its
/// buffers are sized in the constructor, which also runs one transform: a size with a prime factor
/// above 5 sizes KissFFT's scratch buffer there, so `execute` never allocates.
class KissRealFft {
public:
  explicit KissRealFft(int n)
      : n_(n), fft_(std::size_t(n > 1 ? n / 2 : 1), false), in_(std::size_t(n > 0 ? n : 1)),
        out_(std::size_t(n > 1 ? n / 2 : 1)) {
    if (n < 2 || n % 2 != 0)
      throw Error("KissFFT's real FFT needs an even size of at least 2, not " + std::to_string(n));
    execute();
  }
  KissRealFft(const KissRealFft&) = delete;
  KissRealFft& operator=(const KissRealFft&) = delete;

  int size() const noexcept { return n_; }
  double* input() noexcept { return in_.data(); }
  /// Bin k of the last transform (k in [0, n / 2]); KissFFT packs the real DC and Nyquist bins
  /// into its first output.
  std::complex<double> output(int k) const noexcept {
    if (k == 0) return {out_[0].real(), 0.0};
    if (k == n_ / 2) return {out_[0].imag(), 0.0};
    return out_[std::size_t(k)];
  }
  double power(int k) const noexcept {
    const auto z = output(k);
    return power_of(z.real(), z.imag());
  }
  void execute() noexcept { fft_.transform_real(in_.data(), out_.data()); }

private:
  int n_;
  kissfft<double> fft_;
  std::vector<double> in_;
  std::vector<std::complex<double>> out_;
};
#endif

#if defined(CACC_FFT_KISSFFT)
#ifndef CACC_HAVE_KISSFFT
#error "CACC_FFT_KISSFFT: kissfft/kissfft.hh is not installed (Debian: libkissfft-dev)"
#endif
using RealFft = KissRealFft;
#else
using RealFft = FftwRealFft;
#endif

} // namespace cacc::dsp
