#pragma once
// A tiny dataset for cacc-tune's end-to-end tests: two simulated logs, two joints, 40 windows
// a class at most; and a search space of one shape over the given learning rates.
#include "cli_common.hpp"

#include <fstream>
#include <string>

namespace cacc::test {

inline void make_tune_dataset(const TempDir& d) {
  for (int s : {1, 2})
    BOOST_TEST_REQUIRE(run("cacc-simulate --seed " + std::to_string(s) + " --out " +
                           d / ("s" + std::to_string(s) + ".h5"))
                           .status == 0);
  BOOST_TEST_REQUIRE(run("cacc-dataset --logs " + d / "s1.h5" + " " + d / "s2.h5" +
                         " --joints 2 --stride 20 --max-per-class 40 --test-fraction 0 --out " +
                         d / "ds.h5")
                         .status == 0);
}

/// d/space.json: filters 4, units 8 (one candidate), learning_rate over `rates` (a JSON list).
inline void write_tune_space(const TempDir& d, const std::string& rates) {
  std::ofstream(d / "space.json") << R"({"parameters": [
      {"name": "filters", "role": "shape", "values": [4], "default": 4},
      {"name": "units", "role": "shape", "values": [8], "default": 8},
      {"name": "learning_rate", "flag": "--learning-rate", "values": )"
                                  << rates << R"(, "default": 0.001}]})";
}

} // namespace cacc::test
