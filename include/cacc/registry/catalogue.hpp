#pragma once
/// \file
/// The networks compiled into cacc's programs, one entry each: the network type, its cacc-train
/// --net name, and the representations the real-time loop runs it on with the schedules each
/// offers. Everything else is derived: the C++ type string (for generated code) is the entry's
/// own spelling, the display name ("ThesisNet") its last part. Every table reads this list:
/// cacc-train's --net (jobs/train_nets.hpp), the model lookup (registry/networks.hpp), the loop's
/// (network, representation, schedule) triples (registry/loops.hpp). A program instantiates each
/// network once, in a translation unit of its own (registry/instantiate.hpp; cacc's apps have
/// CMake generate one per CACC_NETWORK line below, apps/CMakeLists.txt). Adding a network is one
/// line here (docs/architecture.md, "Adding a network").
#include "cacc/dsp/representation.hpp"
#include "cacc/models/profile.hpp"
#include "cacc/models/thesis.hpp"

#include <algorithm>
#include <cstddef>
#include <string_view>
#include <tuple>
#include <utility>

namespace cacc::registry::catalogue {

/// The joints of the loops of one-joint networks (ThesisNet, ProfileNet: one joint a window, the
/// arm's joints in turn); a whole-arm network's loop has its representation's joints.
inline constexpr int loop_joints = 7;

/// A string as a template argument.
template <std::size_t N>
struct Text {
  char s[N]{};
  constexpr Text(const char (&v)[N]) { std::copy_n(v, N, s); }
  constexpr std::string_view view() const { return {s, N - 1}; }
};

/// The loop's schedules (cacc-replay --schedule): one joint a tick in turn, every joint every
/// tick, or one window of the whole arm every tick.
enum Schedule : unsigned { round_robin = 1, all_joints = 2, whole_arm = 4 };

/// A representation the loop runs the network on, and the schedules it offers with it.
template <class Repr, unsigned Schedules>
struct Loop {
  using R = Repr;
  static constexpr unsigned schedules = Schedules;
};

template <class N, Text Type, Text Flag, class... Loops>
struct Entry {
  using Net = N;
  static constexpr std::string_view type = Type.view(); ///< "cacc::models::ThesisNet"
  static constexpr std::string_view name = type.substr(type.rfind(':') + 1); ///< "ThesisNet"
  static constexpr std::string_view flag = Flag.view();                      ///< cacc-train --net
  using loops = std::tuple<Loops...>;
};

/// One entry: the type as written (under cacc::; a name, such as an alias, since a comma would
/// split the macro's argument), the --net name, then Loop<...>s.
#define CACC_NETWORK(T, flag, ...) Entry<T, "cacc::" #T, flag __VA_OPT__(, ) __VA_ARGS__>

using dsp::repr::FixedDb, dsp::repr::Thesis, dsp::repr::Profile, dsp::repr::ProfileAbs;
using Arm = dsp::repr::ProfileArm<loop_joints>;
using ArmDetrend = dsp::repr::ProfileArmDetrend<loop_joints>;
using ArmDetrend6 = dsp::repr::ProfileArmDetrend<6>;

// clang-format off
using Networks = std::tuple<
  CACC_NETWORK(models::ThesisNet, "thesis", Loop<Thesis, round_robin>, Loop<FixedDb, round_robin>),
  CACC_NETWORK(models::TunedNet, "tuned"),
  CACC_NETWORK(models::ProfileNet, "profile", Loop<Profile, round_robin | all_joints>),
  CACC_NETWORK(models::ProfileAbsNet, "profile_abs", Loop<ProfileAbs, round_robin | all_joints>),
  CACC_NETWORK(models::ProfileArmNet, "profile_arm", Loop<Arm, whole_arm>),
  CACC_NETWORK(models::ProfileArmDetrendNet, "profile_arm_detrend", Loop<ArmDetrend, whole_arm>),
  CACC_NETWORK(models::ProfileArmDetrend7x2Net, "profile_arm_detrend", Loop<ArmDetrend, whole_arm>),
  CACC_NETWORK(models::ProfileArmDetrend6Net, "profile_arm_detrend", Loop<ArmDetrend6, whole_arm>),
  CACC_NETWORK(models::ProfileArmDetrend6x2Net, "profile_arm_detrend", Loop<ArmDetrend6, whole_arm>)
>;
// (The whole-arm network for arms of 6 and 7 joints, three classes and two: cacc-train --logs
// picks the one that fits the logs. Another joint count is one line here, or cacc-export's header
// in a program of one's own. Every entry costs the programs' build about 15 s of compiling.)
// clang-format on
#undef CACC_NETWORK

inline constexpr std::size_t size = std::tuple_size_v<Networks>;
template <std::size_t I>
using at = std::tuple_element_t<I, Networks>;

/// No two entries share a display name, and entries that share a --net name differ in their
/// input or their outputs (cacc-train picks among them by the dataset's shape and classes: one
/// family for arms of 6 and 7 joints, three classes and two).
inline constexpr bool distinct = [] {
  return []<std::size_t... I>(std::index_sequence<I...>) {
    const std::string_view flags[] = {at<I>::flag...}, names[] = {at<I>::name...};
    const std::size_t in[] = {at<I>::Net::input_shape::size...},
                      out[] = {at<I>::Net::output_shape::size...};
    for (std::size_t a = 0; a < size; ++a)
      for (std::size_t b = a + 1; b < size; ++b)
        if (names[a] == names[b] || (flags[a] == flags[b] && in[a] == in[b] && out[a] == out[b]))
          return false;
    return true;
  }
  (std::make_index_sequence<size>{});
}();
static_assert(distinct, "catalogue.hpp: two entries share a network name, or a --net name with "
                        "the same input and outputs");

/// f.template operator()<I>() for every entry's index, in order.
template <class F>
constexpr void for_each_index(F&& f) {
  [&]<std::size_t... I>(std::index_sequence<I...>) { (f.template operator()<I>(), ...); }
  (std::make_index_sequence<size>{});
}

} // namespace cacc::registry::catalogue
