// libFuzzer target: a MATLAB .mat log as cacc-convert reads it (cacc/convert, through matio): the
// table, then the log made of it with its time, labels and timing repairs, resampled to 1 kHz.
#include "cacc/convert/to_log.hpp"
#include "fuzz_common.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string path = cacc::fuzz::as_file(data, size, "log.mat");
  return cacc::fuzz::refuse_or_read([&] {
    const auto t = cacc::convert::read_mat(path);
    if (t.rows() > 20000) return; // a bound on the work per input, not on what is accepted
    cacc::convert::ConvertOptions o;
    if (t.find("label") >= 0) o.label_column = "label";
    (void)cacc::convert::to_log(t, o, path);
    o.resample_hz = 1000;
    (void)cacc::convert::to_log(t, o, path);
  });
}
