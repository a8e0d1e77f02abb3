#pragma once
// The programs' command-line conventions are the library's cli/ room (cacc/cli/flags.hpp, shared
// with generators/); the apps name them apps::.
#include "cacc/cli/flags.hpp"

namespace cacc::apps {
using namespace cacc::cli;
} // namespace cacc::apps
