#pragma once
// The networks cacc-train trains. Each is instantiated once, in its own train_*.cpp (so that the
// two cores compile them in parallel); the declarations here keep any other translation unit that
// names them (cacc-train.cpp) from compiling their training again.
#include "cacc/models/profile.hpp"
#include "cacc/models/thesis.hpp"
#include "net_ops.hpp"

#define CACC_APPS_TRAINED_NET(Net) extern template NetOps net_ops<Net>();

namespace cacc::apps {
CACC_APPS_TRAINED_NET(models::ThesisNet)
CACC_APPS_TRAINED_NET(models::TunedNet)
CACC_APPS_TRAINED_NET(models::ProfileNet)
CACC_APPS_TRAINED_NET(models::ProfileAbsNet)
CACC_APPS_TRAINED_NET(models::ProfileArmNet)
CACC_APPS_TRAINED_NET(models::ProfileArmDetrendNet)
} // namespace cacc::apps

#undef CACC_APPS_TRAINED_NET
