#pragma once
/// \file
/// Activations that conv and dense layers can fuse into their epilogue.
#include <string_view>

namespace cacc {

enum class Act { linear, relu };

constexpr std::string_view act_name(Act a) { return a == Act::relu ? "relu" : "linear"; }

} // namespace cacc
