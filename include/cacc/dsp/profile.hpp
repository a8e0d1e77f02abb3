#pragma once
/// \file
/// The spectrum profile of a window: its 129 PSD bins as a 1 x 129 x C tensor, bin 0 (0 Hz) first.
/// Channels, in this order, for each of the window's joints (one, or the arm's J side by side):
///  - the thesis image's content (optional for several joints): each bin's colour index on the
///    per-window min-max dB scale, over 255 (so a profile computed from a log and one recovered
///    from a thesis PNG are equal);
///  - optionally its absolute level on the fixed dB scale of representation.hpp (what the images
///    lack: the image of x equals that of 7.5 x);
///  - optionally its detrended level: the same scale for the window with its mean removed. The
///    window of 100 samples under the first 100 points of a 256-point Hann window ends in a step,
///    whose leakage carries a joint's steady load into every bin: under the 16 Nm of a wipe, a
///    collision's 2 Nm moves the absolute level by under 0.01 of its scale and the detrended level
///    by 0.1 to 0.3 (docs/realtime.md);
/// then optionally each bin's position, k / 128 (lets a network with global pooling tell where in
/// frequency its filters fired).
/// `ProfileTensor::compute` allocates nothing. `thesis_image_indices` recovers the colour indices
/// from a thesis image (one column; viridis inverted by nearest table entry, exact for images
/// matplotlib or cacc-dataset drew).
#include "cacc/core/error.hpp"
#include "cacc/core/random.hpp"
#include "cacc/dsp/preprocess.hpp"
#include "cacc/dsp/psd.hpp"
#include "cacc/dsp/thesis_image.hpp"
#include "cacc/dsp/viridis_lut.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <vector>

namespace cacc::dsp {

inline constexpr int profile_bins = thesis_image::bins;
/// The fixed dB scale of the absolute channel (as representation.hpp's fixed_db).
inline constexpr double profile_db_lo = -70.0, profile_db_hi = 30.0;

struct ProfileParams {
  bool absolute = false;  ///< add the fixed-scale dB channel
  bool position = true;   ///< add the bin-position channel
  bool content = true;    ///< the image's channel (per-window min-max scale)
  int joints = 1;         ///< joints side by side (each its content, absolute, detrended channels)
  bool detrended = false; ///< add the level of the window with its mean removed
  constexpr int per_joint() const noexcept { return int(content) + int(absolute) + int(detrended); }
  constexpr int channels() const noexcept { return joints * per_joint() + int(position); }
  bool operator==(const ProfileParams&) const = default;
};

/// The profile parameters of a profile representation's name (`profile`: the image's content and
/// the bin position; `profile_abs`: and the absolute level; `profile_arm`: the absolute level of
/// each of `joints` joints and the bin position; `profile_arm_detrend`: each joint's absolute and
/// detrended levels and the bin position), or nothing for other names.
inline std::optional<ProfileParams> profile_params_of(const std::string& name, int joints = 7) {
  if (name == "profile") return ProfileParams{false, true};
  if (name == "profile_abs") return ProfileParams{true, true};
  const bool arm = name == "profile_arm", detrend = name == "profile_arm_detrend";
  if (arm || detrend) {
    if (joints < 2) throw Error(name + " takes 2 or more joints");
    return ProfileParams{true, true, false, joints, detrend};
  }
  return std::nullopt;
}

/// The profile parameters of `name` for tensors of `channels` channels (the arm's representations
/// take their joint count from it), or nothing for other names and for a count that fits none.
inline std::optional<ProfileParams> profile_params_for_channels(const std::string& name,
                                                                int channels) {
  auto p = profile_params_of(name, 2);
  if (p && p->joints > 1) p->joints = std::max(2, (channels - int(p->position)) / p->per_joint());
  if (p && p->channels() != channels) return std::nullopt;
  return p;
}

/// viridis' 8-bit table has two pairs of equal entries (104/105, 137/138): an image cannot tell
/// them apart, so a profile keeps the lower index of each pair, from a log as from an image.
inline constexpr std::array<std::uint8_t, 256> viridis_canonical = [] {
  std::array<std::uint8_t, 256> c{};
  for (int i = 0; i < 256; ++i) {
    int j = 0;
    while (viridis_lut[std::size_t(j)] != viridis_lut[std::size_t(i)]) ++j;
    c[std::size_t(i)] = std::uint8_t(j);
  }
  return c;
}();

/// A dB value on the profile's fixed scale, clamped to [0, 1].
inline float profile_level(double db) noexcept {
  return float(std::clamp((db - profile_db_lo) / (profile_db_hi - profile_db_lo), 0.0, 1.0));
}

/// Joint `joint`'s channels of a profile from its 129 colour indices and (for the absolute and
/// detrended channels) dB values, and the position channel (written with every joint: the same
/// values). out: 129 x p.channels() floats, channels-last.
inline void profile_from_indices(const std::uint8_t* idx, const double* db, ProfileParams p,
                                 float* out, int joint = 0,
                                 const double* db_detrended = nullptr) noexcept {
  const int c = p.channels();
  for (int k = 0; k < profile_bins; ++k) {
    float* o = out + std::size_t(k) * c;
    int j = joint * p.per_joint();
    if (p.content) o[j++] = float(viridis_canonical[idx[k]]) / 255.0f;
    if (p.absolute) o[j++] = profile_level(db[k]);
    if (p.detrended) o[j++] = profile_level(db_detrended[k]);
    if (p.position) o[c - 1] = float(k) / float(profile_bins - 1);
  }
}

class ProfileTensor {
public:
  explicit ProfileTensor(ProfileParams p = {}, SpecgramParams s = {}, Taper t = Taper::nfft)
      : p_(p), taper_(t), spec_(s), psd_(std::size_t(spec_.bins())), z_(psd_.size()),
        zd_(psd_.size()), idx_(psd_.size()), centred_(std::size_t(spec_.params().nfft)) {
    if (spec_.bins() != profile_bins) throw Error("a spectrum profile needs NFFT 256 (129 bins)");
    if (p.joints < 1 || p.per_joint() < 1)
      throw Error("a spectrum profile needs a channel a joint");
  }
  const ProfileParams& params() const noexcept { return p_; }
  int channels() const noexcept { return p_.channels(); }
  std::size_t size() const noexcept { return std::size_t(profile_bins) * channels(); }

  /// window: joints x length samples, joint-major (length at most NFFT; 100 for the thesis's
  /// windows); out: size() floats.
  void compute(std::span<const double> window, float* out) noexcept {
    const std::size_t len = window.size() / std::size_t(p_.joints);
    const std::size_t n = std::min<std::size_t>(len, std::size_t(spec_.params().nfft));
    for (int j = 0; j < p_.joints; ++j) {
      const double* x = window.data() + std::size_t(j) * len;
      psd(x, n);
      for (std::size_t k = 0; k < psd_.size(); ++k) z_[k] = to_db(psd_[k]);
      if (p_.detrended) {
        double mean = 0;
        for (std::size_t i = 0; i < n; ++i) mean += x[i];
        mean /= double(std::max<std::size_t>(n, 1));
        for (std::size_t i = 0; i < n; ++i) centred_[i] = x[i] - mean;
        psd(centred_.data(), n);
        for (std::size_t k = 0; k < psd_.size(); ++k) zd_[k] = to_db(psd_[k]);
      }
      thesis_image::colour_indices(z_.data(), idx_.data());
      profile_from_indices(idx_.data(), z_.data(), p_, out, j, zd_.data());
    }
  }
  /// The colour indices of the last joint computed.
  std::span<const std::uint8_t> indices() const noexcept { return idx_; }

  Taper taper() const noexcept { return taper_; }

private:
  void psd(const double* x, std::size_t n) noexcept {
    if (taper_ == Taper::window)
      spec_.segment_psd_own_taper(x, n, psd_.data());
    else
      spec_.segment_psd(x, n, psd_.data());
  }

  ProfileParams p_;
  Taper taper_;
  Specgram spec_;
  std::vector<double> psd_, z_, zd_;
  std::vector<std::uint8_t> idx_;
  std::vector<double> centred_;
};

/// The viridis entry nearest to an RGB colour, and its squared distance.
inline std::pair<int, int> nearest_viridis(const std::uint8_t* rgb) noexcept {
  int best = 0, dist = 1 << 30;
  for (int i = 0; i < 256; ++i) {
    const auto& v = viridis_lut[std::size_t(i)];
    const int dr = int(rgb[0]) - v[0], dg = int(rgb[1]) - v[1], db = int(rgb[2]) - v[2];
    const int d = dr * dr + dg * dg + db * db;
    if (d < dist) dist = d, best = i;
  }
  return {best, dist};
}

/// The 129 colour indices a thesis image shows (RGB, 3 bytes a pixel, row-major, width x height
/// = 573 x 420): each bin read from the middle one of the rows that show it, in column `width / 2`.
/// Throws cacc::Error (prefixed with `what`) for another size or for colours that are no viridis
/// entry (squared RGB distance above 12: not a thesis spectrogram, or a lossy copy of one).
inline std::array<std::uint8_t, profile_bins>
thesis_image_indices(const std::uint8_t* rgb, int width, int height, const std::string& what) {
  if (width != thesis_image::width || height != thesis_image::height)
    throw Error(what + ": a thesis spectrogram is " + std::to_string(thesis_image::width) + "x" +
                std::to_string(thesis_image::height) + ", this image is " + std::to_string(width) +
                "x" + std::to_string(height));
  std::array<int, profile_bins> first{}, last{};
  first.fill(-1);
  for (int r = 0; r < height; ++r) {
    const int b = thesis_image::row_bins[std::size_t(r)];
    if (first[std::size_t(b)] < 0) first[std::size_t(b)] = r;
    last[std::size_t(b)] = r;
  }
  std::array<std::uint8_t, profile_bins> idx{};
  const int x = width / 2;
  for (int b = 0; b < profile_bins; ++b) {
    const int r = (first[std::size_t(b)] + last[std::size_t(b)]) / 2;
    const auto [i, d] = nearest_viridis(rgb + (std::size_t(r) * width + x) * 3);
    if (d > 12)
      throw Error(what + ": pixel (" + std::to_string(x) + ", " + std::to_string(r) +
                  ") is no viridis colour: not a thesis spectrogram");
    idx[std::size_t(b)] = std::uint8_t(i);
  }
  return idx;
}

/// Augmentation for profiles (training only): per sample a random frequency stretch by a factor
/// in [1 - stretch, 1 + stretch] about 0 Hz, a shift by up to +-shift bins (both as one linear
/// resampling: value at bin k <- the old profile at k / factor - shift, linearly interpolated,
/// held at the ends), then Gaussian noise of sd `noise`, clamped to [0, 1]. The position channel
/// is left alone: it says where a bin is, not what it holds. Setting a value to 0 switches it off.
/// Defaults: shift only. Measured on the thesis data (ProfileNet, 12 epochs, 3 seeds,
/// docs/models.md), the shift gave leave-one-joint-out 0.865 pooled against 0.849 without
/// augmentation, while a stretch of 0.1 and noise of 0.02 each cost accuracy (noise 0.02: grouped
/// CV 0.844 against 0.889).
struct ProfileAugment {
  double stretch = 0, shift = 1.5, noise = 0;
  bool any() const { return stretch > 0 || shift > 0 || noise > 0; }
};

/// Transforms n profiles (129 x p.channels() each) in place.
inline void augment_profiles(float* x, std::size_t n, const ProfileParams& p,
                             const ProfileAugment& a, Rng& r) {
  const int c = p.channels(), content = c - int(p.position);
  std::array<float, profile_bins> old{};
  for (std::size_t s = 0; s < n; ++s) {
    float* v = x + s * std::size_t(profile_bins) * c;
    const double f = 1 + a.stretch * r.uniform(-1, 1), d = a.shift * r.uniform(-1, 1);
    for (int ch = 0; ch < content; ++ch) {
      for (int k = 0; k < profile_bins; ++k) old[std::size_t(k)] = v[std::size_t(k) * c + ch];
      for (int k = 0; k < profile_bins; ++k) {
        const double src = std::clamp(k / f - d, 0.0, double(profile_bins - 1));
        const int k0 = std::min(int(src), profile_bins - 2);
        const double t = src - k0;
        double y = (1 - t) * old[std::size_t(k0)] + t * old[std::size_t(k0 + 1)];
        if (a.noise > 0) y += a.noise * r.normal();
        v[std::size_t(k) * c + ch] = float(std::clamp(y, 0.0, 1.0));
      }
    }
  }
}

} // namespace cacc::dsp
