#pragma once
// What the CSV and MATLAB fuzz targets do with the table they read: the log cacc-convert makes
// of it, at its own rate and resampled to 1 kHz.
#include "cacc/convert/to_log.hpp"

#include <string>

namespace cacc::fuzz {

inline void convert_table(const cacc::convert::Table& t, const std::string& path) {
  if (t.rows() > 20000) return; // a bound on the work per input, not on what is accepted
  cacc::convert::ConvertOptions o;
  if (t.find("label") >= 0) o.label_column = "label";
  (void)cacc::convert::to_log(t, o, path);
  o.resample_hz = 1000;
  (void)cacc::convert::to_log(t, o, path);
}

} // namespace cacc::fuzz
