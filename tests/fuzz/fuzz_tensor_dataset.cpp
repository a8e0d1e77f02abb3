// libFuzzer target: a tensor dataset (docs/dataset-format.md) as cacc-train and cacc-evaluate
// read it, then split into its parts.
#include "cacc/data/tensor_dataset.hpp"
#include "fuzz_common.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string path = cacc::fuzz::hdf5_input(data, size, "dataset.h5", CACC_FUZZ_TEMPLATES);
  if (path.empty()) return 0;
  return cacc::fuzz::refuse_or_read([&] {
    const auto d = cacc::data::read_tensor_dataset(path);
    for (std::uint8_t s = 0; s < 3; ++s) (void)d.select(s);
  });
}
