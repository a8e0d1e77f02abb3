#pragma once
/// \file
/// Window -> network input representations, selected by template parameter. `Thesis` is the
/// thesis's image (ThesisTensor). The others keep what it throws away:
///  - `FixedDb`: the thesis's geometry and colours on a fixed dB scale, no CLAHE: absolute
///    amplitude survives (the thesis image of x equals that of 7.5 x; this one does not);
///  - `TimeFrequency`: a true spectrogram, NFFT 32 with a hop of 4 (18 frames x 17 bins of the 100
///    samples), so *when* in the window energy arrives is visible;
///  - `MultiJoint<J>`: J joints as channels, each its PSD on the fixed dB scale.
/// All give 32 x 32 x C tensors in [0, 1]; `compute` allocates nothing. The spectrum profiles of
/// profile.hpp (1 x 129 x C: `profile`, `profile_abs`) are on offer at run time too
/// (make_window_tensor).
#include "cacc/core/error.hpp"
#include "cacc/core/shape.hpp"
#include "cacc/dsp/opencv_compat.hpp"
#include "cacc/dsp/profile.hpp"
#include "cacc/dsp/psd.hpp"
#include "cacc/dsp/thesis_image.hpp"
#include "cacc/dsp/thesis_tensor.hpp"

#include <algorithm>
#include <array>
#include <memory>
#include <span>
#include <string>
#include <tuple>
#include <vector>

namespace cacc::dsp {

/// The fixed dB scale (PSD of a torque in Nm^2/Hz): -70 dB is sensor noise, +30 dB a hard impact.
inline constexpr double fixed_db_lo = -70.0, fixed_db_hi = 30.0;

namespace repr {
struct Thesis {
  static constexpr int joints = 1, channels = 3;
  static constexpr const char* name = "thesis";
  static constexpr const char* type = "cacc::dsp::repr::Thesis";
};
struct FixedDb {
  static constexpr int joints = 1, channels = 3;
  static constexpr const char* name = "fixed_db";
  static constexpr const char* type = "cacc::dsp::repr::FixedDb";
};
struct TimeFrequency {
  static constexpr int joints = 1, channels = 3;
  static constexpr const char* name = "time_frequency";
  static constexpr const char* type = "cacc::dsp::repr::TimeFrequency";
};
template <int J>
struct MultiJoint {
  static_assert(J >= 1, "at least one joint");
  static constexpr int joints = J, channels = J;
  static constexpr const char* name = "multi_joint";
};
/// The spectrum profiles of profile.hpp: 1 x 129 x channels.
struct Profile {
  static constexpr int joints = 1, channels = 2;
  static constexpr const char* name = "profile";
  static constexpr const char* type = "cacc::dsp::repr::Profile";
  static constexpr ProfileParams params{false, true};
};
struct ProfileAbs {
  static constexpr int joints = 1, channels = 3;
  static constexpr const char* name = "profile_abs";
  static constexpr const char* type = "cacc::dsp::repr::ProfileAbs";
  static constexpr ProfileParams params{true, true};
};
/// The arm's J joints side by side: each joint's absolute level (fixed dB scale), then the bin
/// position: 1 x 129 x (J + 1). One window (and one class) for the whole arm: a collision on link k
/// makes torque on joints 1..k alone, an intended contact at the tool on all of them. Detrended:
/// each joint's detrended level (profile.hpp) beside its absolute one, 1 x 129 x (2 J + 1)
/// (`profile_arm_detrend`).
template <int J, bool Detrended = false>
struct ProfileArm {
  static_assert(J >= 2, "at least two joints");
  static constexpr int joints = J, channels = (Detrended ? 2 : 1) * J + 1;
  static constexpr const char* name = Detrended ? "profile_arm_detrend" : "profile_arm";
  static constexpr ProfileParams params{true, true, false, J, Detrended};
};
template <int J>
using ProfileArmDetrend = ProfileArm<J, true>;

template <class R>
concept ProfileRepr = requires {
  R::params;
};

/// Every representation, once: the list names and whole-arm lookups read (the arm's ones at 7
/// joints; their names do not depend on it).
using All = std::tuple<Thesis, FixedDb, TimeFrequency, MultiJoint<7>, Profile, ProfileAbs,
                       ProfileArm<7>, ProfileArmDetrend<7>>;
} // namespace repr

/// Every representation's name, in repr::All's order.
inline std::vector<std::string> representation_list() {
  return std::apply([](auto... r) { return std::vector<std::string>{decltype(r)::name...}; },
                    repr::All{});
}

/// "thesis, fixed_db, ...": every representation's name.
inline std::string representation_names() {
  std::string s;
  for (const auto& n : representation_list()) s += (s.empty() ? "" : ", ") + n;
  return s;
}

/// The C++ type of a one-joint representation (for generated code), or "" for another name.
inline std::string representation_type(const std::string& name) {
  std::string t;
  const auto one = [&]<class R>(R) {
    if constexpr (requires { R::type; })
      if (name == R::name) t = R::type;
  };
  std::apply([&](auto... r) { (one(r), ...); }, repr::All{});
  return t;
}

/// Whether the representation `name` holds the whole arm in one window (multi_joint,
/// profile_arm, profile_arm_detrend) rather than one joint.
inline bool whole_arm_representation(const std::string& name) {
  return std::apply(
      [&](auto... r) { return ((name == decltype(r)::name && decltype(r)::joints > 1) || ...); },
      repr::All{});
}

template <class R>
class WindowTensor {
public:
  static constexpr int size = 32, joints = R::joints, channels = R::channels;
  static constexpr std::size_t elems = std::size_t(size) * size * channels;

  explicit WindowTensor(PreprocessParams p = {})
      : thesis_(p), spec_(std::is_same_v<R, repr::TimeFrequency> ? SpecgramParams{32, 28, 1000.0}
                                                                 : SpecgramParams{}),
        psd_(std::size_t(spec_.bins()) * 18), z_(psd_.size()) {
    rows_ = thesis_row_weights(size);
  }

  /// samples: joints x length, joint-major (length <= 256; 100 for the thesis's windows).
  void compute(std::span<const double> samples, float* out) noexcept {
    const std::size_t len = samples.size() / joints;
    if constexpr (std::is_same_v<R, repr::Thesis>) {
      thesis_.compute(samples.first(len), out);
    } else if constexpr (std::is_same_v<R, repr::FixedDb>) {
      column_db(samples.first(len));
      for (int y = 0; y < size; ++y)
        for (int c = 0; c < 3; ++c) {
          double v = 0;
          for (auto [b, w] : rows_[std::size_t(y)])
            v += w * viridis_lut[fixed_index(z_[std::size_t(b)])][c];
          const float f = float(opencv::saturate_u8(float(v))) / 255.0f;
          for (int x = 0; x < size; ++x) out[(std::size_t(y) * size + x) * 3 + c] = f;
        }
    } else if constexpr (std::is_same_v<R, repr::TimeFrequency>) {
      const int bins = spec_.bins(), frames = spec_.segments(len);
      spec_.psd(samples.first(len), psd_);
      double lo = 1e300, hi = -1e300;
      for (std::size_t k = 0; k < std::size_t(bins * frames); ++k) {
        z_[k] = to_db(psd_[k]);
        lo = std::min(lo, z_[k]), hi = std::max(hi, z_[k]);
      }
      const double range = hi > lo ? hi - lo : 1.0;
      for (int y = 0; y < size; ++y) {
        const int b = bins - 1 - y * bins / size; // high frequencies at the top, as in an image
        for (int x = 0; x < size; ++x) {
          const int f = x * frames / size;
          const int i =
              std::clamp(int((z_[std::size_t(b * frames + f)] - lo) / range * 256.0), 0, 255);
          for (int c = 0; c < 3; ++c)
            out[(std::size_t(y) * size + x) * 3 + c] =
                float(viridis_lut[std::size_t(i)][c]) / 255.0f;
        }
      }
    } else {
      for (int j = 0; j < joints; ++j) {
        column_db(samples.subspan(std::size_t(j) * len, len));
        for (int y = 0; y < size; ++y) {
          double v = 0;
          for (auto [b, w] : rows_[std::size_t(y)]) v += w * scaled(z_[std::size_t(b)]);
          for (int x = 0; x < size; ++x) out[(std::size_t(y) * size + x) * joints + j] = float(v);
        }
      }
    }
  }

private:
  void column_db(std::span<const double> x) noexcept {
    spec_.segment_psd(x.data(), std::min<std::size_t>(x.size(), 256), psd_.data());
    for (int k = 0; k < spec_.bins(); ++k) z_[std::size_t(k)] = to_db(psd_[std::size_t(k)]);
  }
  static double scaled(double z) noexcept {
    return std::clamp((z - fixed_db_lo) / (fixed_db_hi - fixed_db_lo), 0.0, 1.0);
  }
  static std::size_t fixed_index(double z) noexcept {
    return std::size_t(std::clamp(int(scaled(z) * 256.0), 0, 255));
  }

  ThesisTensor thesis_;
  Specgram spec_;
  std::vector<double> psd_, z_;
  std::vector<std::vector<std::pair<int, double>>> rows_;
};

/// A profile representation with WindowTensor's interface (compile-time size, compute()).
template <repr::ProfileRepr R>
class ProfileWindowTensor {
public:
  static constexpr int joints = R::joints, channels = R::channels;
  static constexpr std::size_t elems = std::size_t(profile_bins) * channels;
  static_assert(R::params.channels() == channels);
  ProfileWindowTensor() : t_(R::params) {}
  /// (of the preprocessing only its taper applies to a profile)
  explicit ProfileWindowTensor(const PreprocessParams& p) : t_(R::params, {}, p.taper) {}
  void compute(std::span<const double> samples, float* out) noexcept { t_.compute(samples, out); }

private:
  ProfileTensor t_;
};

/// The tensor code of a representation chosen at compile time.
template <class R>
struct window_tensor {
  using type = WindowTensor<R>;
};
template <repr::ProfileRepr R>
struct window_tensor<R> {
  using type = ProfileWindowTensor<R>;
};
template <class R>
using window_tensor_t = typename window_tensor<R>::type;

/// A representation picked at run time (by a model file's or a dataset's `representation`), for
/// programs that serve any model. compute() is as WindowTensor's.
class AnyWindowTensor {
public:
  virtual ~AnyWindowTensor() = default;
  virtual int joints() const noexcept = 0;
  virtual DynShape shape() const noexcept = 0; ///< of the tensor compute() writes
  std::size_t elems() const noexcept { return shape().size(); }
  virtual void compute(std::span<const double> samples, float* out) noexcept = 0;
};

template <class R>
class WindowTensorModel final : public AnyWindowTensor {
public:
  explicit WindowTensorModel(const PreprocessParams& p)
      : t_(p), size_(std::is_same_v<R, repr::Thesis> ? p.size : WindowTensor<R>::size) {}
  int joints() const noexcept override { return R::joints; }
  DynShape shape() const noexcept override { return {size_, size_, R::channels}; }
  void compute(std::span<const double> samples, float* out) noexcept override {
    t_.compute(samples, out);
  }

private:
  WindowTensor<R> t_;
  int size_;
};

/// A spectrum profile (profile.hpp) behind the same interface.
class ProfileTensorModel final : public AnyWindowTensor {
public:
  explicit ProfileTensorModel(ProfileParams p, Taper t = Taper::nfft) : t_(p, {}, t) {}
  int joints() const noexcept override { return t_.params().joints; }
  DynShape shape() const noexcept override { return {1, profile_bins, t_.channels()}; }
  void compute(std::span<const double> samples, float* out) noexcept override {
    t_.compute(samples, out);
  }

private:
  ProfileTensor t_;
};

/// The representation called `name` (thesis | fixed_db | time_frequency | multi_joint | profile |
/// profile_abs | profile_arm | profile_arm_detrend; multi_joint for 2, 3 or 7 joints, the
/// profile_arm ones for 2 or more).
/// Throws cacc::Error for anything else.
inline std::unique_ptr<AnyWindowTensor>
make_window_tensor(const std::string& name, const PreprocessParams& p, int joints = 1) {
  if (name == "thesis") return std::make_unique<WindowTensorModel<repr::Thesis>>(p);
  if (name == "fixed_db") return std::make_unique<WindowTensorModel<repr::FixedDb>>(p);
  if (name == "time_frequency") return std::make_unique<WindowTensorModel<repr::TimeFrequency>>(p);
  if (const auto pp = profile_params_of(name, joints))
    return std::make_unique<ProfileTensorModel>(*pp, p.taper);
  if (name == "multi_joint") {
    if (joints == 2) return std::make_unique<WindowTensorModel<repr::MultiJoint<2>>>(p);
    if (joints == 3) return std::make_unique<WindowTensorModel<repr::MultiJoint<3>>>(p);
    if (joints == 7) return std::make_unique<WindowTensorModel<repr::MultiJoint<7>>>(p);
    throw Error("multi_joint takes 2, 3 or 7 joints, not " + std::to_string(joints));
  }
  throw Error("unknown representation '" + name + "' (" + representation_names() + ")");
}

} // namespace cacc::dsp
