#pragma once
/// \file
/// Power spectral density exactly as matplotlib's `mlab.specgram` computes it with the defaults the
/// thesis used: NFFT 256, `np.hanning(NFFT)` window, noverlap 128, no detrending, a window shorter
/// than NFFT zero-padded to NFFT *before* windowing (so 100 samples are weighted by
/// hanning256[0:100]), one-sided with the non-DC, non-Nyquist bins doubled, divided by
/// Fs * sum(window^2) (`scale_by_freq`). Output layout is matplotlib's: [bin][segment].
#include "cacc/core/error.hpp"
#include "cacc/dsp/fft.hpp"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <numbers>
#include <span>
#include <vector>

namespace cacc::dsp {

struct SpecgramParams {
  int nfft = 256;
  int noverlap = 128;
  double fs = 1000.0;
};

/// The specgram on FFT backend Fft (fft.hpp): `Specgram` is the build's.
template <class Fft = RealFft>
class BasicSpecgram {
public:
  explicit BasicSpecgram(SpecgramParams p = {})
      : p_(p), fft_(p.nfft), window_(std::size_t(p.nfft)) {
    if (p.noverlap < 0 || p.noverlap >= p.nfft) throw Error("noverlap must be in [0, nfft)");
    if (!(p.fs > 0)) throw Error("sample rate must be positive");
    double s = 0;
    for (int i = 0; i < p.nfft; ++i) {
      // np.hanning: the symmetric Hann window 0.5 - 0.5 cos(2 pi i / (N - 1)).
      window_[std::size_t(i)] = 0.5 - 0.5 * std::cos(2.0 * std::numbers::pi * i / (p.nfft - 1));
      s += window_[std::size_t(i)] * window_[std::size_t(i)];
    }
    scale_ = 1.0 / (p.fs * s);
  }

  const SpecgramParams& params() const noexcept { return p_; }
  int bins() const noexcept { return p_.nfft / 2 + 1; }
  /// Segments matplotlib computes for n samples (1 when n <= nfft: the window is zero-padded).
  int segments(std::size_t n) const noexcept {
    if (n <= std::size_t(p_.nfft)) return 1;
    return int((n - std::size_t(p_.noverlap)) / std::size_t(p_.nfft - p_.noverlap));
  }
  /// Frequency of bin k in Hz.
  double frequency(int k) const noexcept { return k * p_.fs / p_.nfft; }

  /// PSD of the whole signal: out[k * segments + s], out.size() >= bins() * segments(x.size()).
  void psd(std::span<const double> x, std::span<double> out) noexcept {
    const int segs = segments(x.size());
    const std::size_t step = std::size_t(p_.nfft - p_.noverlap);
    for (int s = 0; s < segs; ++s) {
      const std::size_t start = std::size_t(s) * step;
      const std::size_t len = std::min<std::size_t>(std::size_t(p_.nfft), x.size() - start);
      segment(x.data() + start, len);
      for (int k = 0; k < bins(); ++k) out[std::size_t(k) * segs + s] = power_[k];
    }
  }

  /// PSD of one segment of len <= nfft samples (zero-padded): out[k], k < bins().
  void segment_psd(const double* x, std::size_t len, double* out) noexcept {
    segment(x, len);
    for (int k = 0; k < bins(); ++k) out[k] = power_[k];
  }

  /// The same with the Hann window over the segment's own len samples (np.hanning(len)), then
  /// zero-padded to nfft, and scaled by that window's sum of squares: what scipy.signal.periodogram
  /// (window 'hann', sym, nfft) gives. matplotlib's rule weights a short window by the first
  /// points of a 256-point Hann, nearly 0 for the 10 samples of 100 ms at 100 Hz; this one tapers
  /// whatever the window's length. Allocates nothing (the window is remade when len changes).
  void segment_psd_own_taper(const double* x, std::size_t len, double* out) noexcept {
    len = std::min(len, std::size_t(p_.nfft));
    if (len != own_len_) {
      own_len_ = len;
      double s = 0;
      for (std::size_t i = 0; i < len; ++i) {
        own_[i] = len < 2
                      ? 1.0
                      : 0.5 - 0.5 * std::cos(2.0 * std::numbers::pi * double(i) / double(len - 1));
        s += own_[i] * own_[i];
      }
      own_scale_ = s > 0 ? 1.0 / (p_.fs * s) : 0.0;
    }
    double* in = fft_.input();
    for (std::size_t i = 0; i < std::size_t(p_.nfft); ++i) in[i] = i < len ? x[i] * own_[i] : 0.0;
    fft_.execute();
    power(own_scale_);
    for (int k = 0; k < bins(); ++k) out[k] = power_[k];
  }

private:
  void segment(const double* x, std::size_t len) noexcept {
    double* in = fft_.input();
    const std::size_t n = std::size_t(p_.nfft);
    for (std::size_t i = 0; i < n; ++i) in[i] = (i < len ? x[i] : 0.0) * window_[i];
    fft_.execute();
    power(scale_);
  }
  void power(double scale) noexcept {
    const int nb = bins();
    for (int k = 0; k < nb; ++k) {
      const bool doubled = k > 0 && !(p_.nfft % 2 == 0 && k == nb - 1);
      power_[k] = fft_.power(k) * scale * (doubled ? 2.0 : 1.0);
    }
  }

  SpecgramParams p_;
  Fft fft_;
  std::vector<double> window_;
  double scale_ = 1;
  std::vector<double> power_ = std::vector<double>(std::size_t(p_.nfft / 2 + 1));
  std::vector<double> own_ = std::vector<double>(std::size_t(p_.nfft)); ///< the own-length Hann
  std::size_t own_len_ = 0;
  double own_scale_ = 0;
};

using Specgram = BasicSpecgram<>;

/// 10 log10(p), with p floored at 1e-30 (-300 dB) so an all-zero window stays finite.
inline double to_db(double p) noexcept { return 10.0 * std::log10(p > 1e-30 ? p : 1e-30); }

} // namespace cacc::dsp
