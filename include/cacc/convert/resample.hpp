#pragma once
/// \file
/// Band-limited resampling of uniformly sampled channels (libsoxr, its very-high-quality
/// polyphase filter: the anti-aliasing a change of rate needs; linear interpolation would fold
/// everything above the new Nyquist frequency back into the band).
#include "cacc/core/error.hpp"

#include <soxr.h>
#include <sys/mman.h>

#include <cmath>
#include <cstdlib>
#include <string>
#include <vector>

namespace cacc::convert {

/// Resamples `n` frames of `channels` interleaved values from `in_hz` to `out_hz`. Returns
/// round(n * out_hz / in_hz) frames, the first at the same instant as the input's first.
inline std::vector<double> resample(const std::vector<double>& interleaved, std::size_t channels,
                                    double in_hz, double out_hz) {
  if (channels == 0 || interleaved.size() % channels != 0)
    throw Error("resample: the samples are not whole frames of " + std::to_string(channels));
  if (!(in_hz > 0) || !(out_hz > 0) || !std::isfinite(in_hz) || !std::isfinite(out_hz))
    throw Error("resample: rates must be positive");
  const std::size_t n = interleaved.size() / channels;
  const auto m = std::size_t(std::llround(double(n) * out_hz / in_hz));
  std::vector<double> out(m * channels);
  if (n == 0 || m == 0) return out;
  // libsoxr does not check its own allocations: short of memory (ulimit -v) it wrote through a
  // null pointer. The memory it works in (its buffers of the input and output, and the filter)
  // is made sure of first, and refused in one line when it is not there.
  {
    const std::size_t need = (n + m) * channels * sizeof(double) + (1u << 20);
    // (mapped and unmapped directly: a malloc'ed probe would raise malloc's mmap threshold and
    // leave the heap larger than before)
    void* probe = ::mmap(nullptr, need, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
    if (probe == MAP_FAILED)
      throw Error("not enough memory to resample " + std::to_string(n) + " samples to " +
                  std::to_string(m) + " (about " + std::to_string((need >> 20) + 1) + " MB more)");
    ::munmap(probe, need);
  }
  const soxr_io_spec_t io = soxr_io_spec(SOXR_FLOAT64_I, SOXR_FLOAT64_I);
  const soxr_quality_spec_t q = soxr_quality_spec(SOXR_VHQ, 0);
  // A resampler streamed to its end: soxr_oneshot stopped short downsampling by 10 (1 kHz to
  // 100 Hz: 5 386 of 6 449 frames made), the rest still in its filter. The input is given whole,
  // then flushed (null input) until the output is full or nothing more comes.
  soxr_error_t e = nullptr;
  soxr_t s = soxr_create(in_hz, out_hz, unsigned(channels), &e, &io, &q, nullptr);
  if (!s || e) throw Error(std::string("resample: soxr: ") + (e ? e : "cannot create"));
  std::size_t made = 0, in_at = 0;
  for (int idle = 0; made < m && idle < 4;) {
    std::size_t used = 0, done = 0;
    const bool input_left = in_at < n;
    e = soxr_process(s, input_left ? interleaved.data() + in_at * channels : nullptr,
                     input_left ? n - in_at : 0, &used, out.data() + made * channels, m - made,
                     &done);
    if (e) break;
    in_at += used, made += done;
    idle = input_left || done ? 0 : idle + 1;
  }
  soxr_delete(s);
  if (e) throw Error(std::string("resample: soxr: ") + e);
  if (made != m)
    throw Error("resample: soxr made " + std::to_string(made) + " of " + std::to_string(m) +
                " frames");
  return out;
}

} // namespace cacc::convert
