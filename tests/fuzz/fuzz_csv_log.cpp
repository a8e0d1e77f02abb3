// libFuzzer target: a lab's CSV log as cacc-convert reads it (cacc/convert): the table, then
// the log made of it with its time, labels and timing repairs, and resampled to 1 kHz.
#include "convert_table.hpp"
#include "fuzz_common.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string path = cacc::fuzz::as_file(data, size, "log.csv");
  return cacc::fuzz::refuse_or_read(
      [&] { cacc::fuzz::convert_table(cacc::convert::read_csv(path), path); });
}
