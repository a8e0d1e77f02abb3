#pragma once
/// \file
/// The thesis's networks, layer for layer as its Keras code built them: every conv (and the
/// dense 128) carries a ReLU and is followed by BatchNormalization (epsilon 1e-3).
#include "cacc/layers/layers.hpp"

namespace cacc::models {

inline constexpr int default_classes = 3; ///< No Contact, Contact, Collision

/// 3 blocks of (conv, conv, max-pool, dropout) with F1, F2, F3 filters, dense U, softmax.
template <int F1, int F2, int F3, int U, int Classes>
using ThesisFamily =
    Sequential<Input<32, 32, 3>,                                                         //
               Conv2D<F1, 5, Act::relu>, BatchNorm, Conv2D<F1, 3, Act::relu>, BatchNorm, //
               MaxPool2D<2>, Dropout<0.2f>,                                              //
               Conv2D<F2, 3, Act::relu>, BatchNorm, Conv2D<F2, 3, Act::relu>, BatchNorm, //
               MaxPool2D<2>, Dropout<0.3f>,                                              //
               Conv2D<F3, 3, Act::relu>, BatchNorm, Conv2D<F3, 3, Act::relu>, BatchNorm, //
               MaxPool2D<2>, Dropout<0.4f>,                                              //
               Flatten, Dense<U, Act::relu>, BatchNorm, Dropout<0.5f>, Dense<Classes>, Softmax>;

/// The thesis's fixed network: 32/64/128 filters, dense 128 (80.9 MFLOP per image).
template <int Classes = default_classes>
using ThesisNetT = ThesisFamily<32, 64, 128, 128, Classes>;
using ThesisNet = ThesisNetT<>;

/// The thesis's tuned variant: 64 filters in all six convs, dense 64.
template <int Classes = default_classes>
using TunedNetT = ThesisFamily<64, 64, 64, 64, Classes>;
using TunedNet = TunedNetT<>;

} // namespace cacc::models
