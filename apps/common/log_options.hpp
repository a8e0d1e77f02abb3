#pragma once
// The log-reading flags are the library's cli/ room (cacc/cli/log_flags.hpp).
#include "cacc/cli/log_flags.hpp"
#include "common/flags.hpp"
