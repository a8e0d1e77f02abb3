#pragma once
// The thesis's real training set (../shared/thesis-data) is not part of the project: tests that
// read it skip when it is absent.
#include <boost/test/unit_test.hpp>

#include <filesystem>
#include <string>

namespace cacc::test {

inline bool thesis_data_present() {
  return std::filesystem::exists(std::string(CACC_THESIS_DATA) + "/Train.csv");
}
inline auto needs_thesis_data() {
  return boost::unit_test::precondition(
      [](boost::unit_test::test_unit_id) { return thesis_data_present(); });
}

} // namespace cacc::test
