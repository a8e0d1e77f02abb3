#pragma once
/// \file
/// ProfileNet: a 1-D CNN over a window's spectrum profile (docs/models.md). Each thesis image is
/// one FFT segment drawn 573 times side by side, so a 1 x 129 profile of its PSD bins carries all
/// it shows; this net reads the profile (channel 0) and each bin's position (channel 1, 0..1) with
/// two 5-tap convolutions, pools globally (mean and max of each filter) and classifies.
#include "cacc/layers/layers.hpp"

namespace cacc::models {

inline constexpr int profile_bins = 129; ///< PSD bins of a 256-point segment (NFFT of the thesis)

/// conv5-F1, BatchNorm, pool 2, conv5-F2, BatchNorm, global mean+max, dense U, softmax.
template <int Bins, int Channels, int F1, int F2, int U, int Classes>
using ProfileFamily = Sequential<Input<1, Bins, Channels>,                              //
                                 Conv1D<F1, 5, Act::relu>, BatchNorm, MaxPool1D<2>,     //
                                 Conv1D<F2, 5, Act::relu>, BatchNorm, GlobalAvgMaxPool, //
                                 Dense<U, Act::relu>, Dropout<0.3f>, Dense<Classes>, Softmax>;

/// 129 bins x (profile, bin position), 16 and 32 filters, dense 32 (0.4 MFLOP per window).
template <int Classes = 3>
using ProfileNetT = ProfileFamily<profile_bins, 2, 16, 32, 32, Classes>;
using ProfileNet = ProfileNetT<>;

/// ProfileNet with the absolute-level channel the images lack (representation profile_abs:
/// image content, fixed-scale dB, bin position), for logs.
template <int Classes = 3>
using ProfileAbsNetT = ProfileFamily<profile_bins, 3, 16, 32, 32, Classes>;
using ProfileAbsNet = ProfileAbsNetT<>;

/// The whole arm in one window (representation profile_arm: the absolute level of each of 7
/// joints, bin position), one class for the arm; 32 filters in both convolutions.
template <int Classes = 3>
using ProfileArmNetT = ProfileFamily<profile_bins, 8, 32, 32, 32, Classes>;
using ProfileArmNet = ProfileArmNetT<>;

/// ProfileArmNet reading each joint's detrended level beside its absolute one (representation
/// profile_arm_detrend, 2 J + 1 channels: 15 for 7 joints): a change on a joint under a steady
/// load. Its weights depend on the joint count J (the first convolution reads every joint's
/// channels) and on the classes (3: the thesis's; 2: No Contact and Collision).
template <int Classes = 3, int J = 7>
using ProfileArmDetrendNetT = ProfileFamily<profile_bins, 2 * J + 1, 32, 32, 32, Classes>;
using ProfileArmDetrendNet = ProfileArmDetrendNetT<>;
/// For arms of 6 joints (UR, Doosan, Kinova Gen3 lite, xArm 6): three classes and two (both in the
/// apps' catalogue, registry/catalogue.hpp).
using ProfileArmDetrend6Net = ProfileArmDetrendNetT<3, 6>;
using ProfileArmDetrend6x2Net = ProfileArmDetrendNetT<2, 6>;
/// For arms of 7 joints whose labels say only "collision" (two classes; in the apps' catalogue).
using ProfileArmDetrend7x2Net = ProfileArmDetrendNetT<2, 7>;

} // namespace cacc::models
