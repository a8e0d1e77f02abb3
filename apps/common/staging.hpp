#pragma once
// The apps' outputs are staged by io::Staging (cacc/io/staging.hpp).
#include "cacc/io/staging.hpp"

namespace cacc::apps {
using io::Staging;
} // namespace cacc::apps
