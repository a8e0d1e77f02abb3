// libFuzzer target: a MATLAB .mat log as cacc-convert reads it (cacc/convert, through matio): the
// table, then the log made of it with its time, labels and timing repairs, resampled to 1 kHz.
#include "convert_table.hpp"
#include "fuzz_common.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string path = cacc::fuzz::as_file(data, size, "log.mat");
  return cacc::fuzz::refuse_or_read(
      [&] { cacc::fuzz::convert_table(cacc::convert::read_mat(path), path); });
}
