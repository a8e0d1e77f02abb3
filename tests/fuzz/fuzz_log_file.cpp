// libFuzzer target: a torque log (docs/log-format.md) as every --log reader takes it, with and
// without the NaN hold policy.
#include "cacc/io/log_file.hpp"
#include "fuzz_common.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string path = cacc::fuzz::hdf5_input(data, size, "log.h5", CACC_FUZZ_TEMPLATES);
  if (path.empty()) return 0;
  cacc::fuzz::refuse_or_read([&] { (void)cacc::io::read_log(path); });
  return cacc::fuzz::refuse_or_read([&] {
    cacc::io::LogReadOptions o;
    o.non_finite = cacc::io::NonFinite::hold;
    (void)cacc::io::read_log(path, o);
  });
}
