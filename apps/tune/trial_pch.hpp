// What every cacc-tune candidate includes, precompiled once per build (GCC; apps/CMakeLists.txt)
// and put first in a candidate's compile with -include: a candidate then parses only its own
// header (docs/tuning.md).
#include "cacc/models/profile.hpp"
#include "cacc/models/thesis.hpp"
#include "cacc/jobs/net_ops.hpp"
#include "common/train_main.hpp"
