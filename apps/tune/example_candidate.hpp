// The shape of a cacc-tune candidate header (cacc-tune writes one per candidate into its work
// directory): the network type as cacc::tune::Candidate. This one is what `cmake --build build
// --target cacc-trial` compiles.
#pragma once
#include "cacc/models/thesis.hpp"

namespace cacc::tune {
using Candidate = cacc::models::ThesisFamily<32, 32, 32, 32, cacc::models::default_classes>;
inline constexpr const char* candidate_name = "filters=32 units=32";
inline constexpr const char* candidate_type =
    "cacc::models::ThesisFamily<32, 32, 32, 32, cacc::models::default_classes>";
} // namespace cacc::tune
