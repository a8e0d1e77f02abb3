#pragma once
// The search space's run-time flags checked before anything compiles: every value of every
// flagged parameter, with --trial-args, goes once through the fixed trainer's own validators
// (cacc-train --check-flags, the same train_main every trial trainer runs). A bad flag in the
// space used to fail every trial, each after a candidate's compile (39 s).
#include "cacc/core/error.hpp"
#include "cacc/tune/space.hpp"
#include "process.hpp"

#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>

#include <filesystem>
#include <sstream>
#include <string>
#include <vector>

namespace cacc::tune {

/// Throws one line naming the space file, the parameter and its value (or --trial-args) and
/// the trainer's own error when cacc-train refuses them. `fixed` are the arguments every trial
/// gets besides the space's (e.g. --kfold K).
inline void check_trial_flags(const std::filesystem::path& trainer, const Space& space,
                              const std::string& space_path, const std::string& dataset,
                              const std::string& trial_args,
                              const std::vector<std::string>& fixed) {
  namespace fs = std::filesystem;
  // The trainer's output goes to a directory of this process's own (mkdtemp: a name nobody
  // could plant a link at; a predictable /tmp/cacc-tune-check-PID.txt let one overwrite any
  // file the user could write).
  std::string dir_template = (fs::temp_directory_path() / "cacc-tune-check-XXXXXX").string();
  if (!::mkdtemp(dir_template.data()))
    throw Error(fs::temp_directory_path().string() + ": cannot make a private directory (" +
                std::strerror(errno) + ")");
  struct Remove {
    fs::path dir;
    ~Remove() {
      std::error_code ec;
      fs::remove_all(dir, ec);
    }
  } remove{dir_template};
  const fs::path log = remove.dir / "check.txt";
  std::vector<std::string> base = {trainer.string(), "--net", "thesis",
                                   "--dataset",      dataset, "--check-flags"};
  base.insert(base.end(), fixed.begin(), fixed.end());
  std::istringstream extra(trial_args);
  for (std::string w; extra >> w;) base.push_back(w);
  auto refused = [&](const std::vector<std::string>& argv) -> std::string {
    const int status = run_and_wait(argv, log);
    const std::string why = tail_of(log, 1);
    std::error_code ec;
    fs::remove(log, ec);
    if (WIFEXITED(status) && WEXITSTATUS(status) == 0) return {};
    return why.empty() ? describe_status(status) : why;
  };
  if (const auto why = refused(base); !why.empty())
    throw Error("--trial-args '" + trial_args + "': " + why);
  for (const auto& p : space.params) {
    if (p.shape || p.flag.empty()) continue;
    for (const auto& v : p.values) {
      auto argv = base;
      const std::string text = flag_text(v);
      argv.insert(argv.end(), {p.flag, text});
      if (const auto why = refused(argv); !why.empty())
        throw Error(space_path + ": parameter " + p.name + " = " + text + " (" + p.flag +
                    "): " + why);
    }
  }
}

} // namespace cacc::tune
