// libFuzzer target: a thesis-format dataset's CSV files. The input is labels.csv, a line "--",
// then Train.csv; the rows may name the one image the scratch dataset holds (Train/0/a.png, a
// real 573x420 spectrogram), which is then decoded and its profile read as cacc-train does.
#include "cacc/data/thesis_dataset.hpp"
#include "cacc/data/thesis_images.hpp"
#include "cacc/dsp/profile.hpp"
#include "fuzz_common.hpp"

#include <filesystem>

#ifndef CACC_FUZZ_IMAGE
#error "CACC_FUZZ_IMAGE: a thesis spectrogram PNG"
#endif

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  namespace fs = std::filesystem;
  const fs::path dir = cacc::fuzz::scratch() / "thesis";
  static const bool once = [&] {
    fs::create_directories(dir / "Train" / "0");
    fs::copy_file(CACC_FUZZ_IMAGE, dir / "Train" / "0" / "a.png",
                  fs::copy_options::overwrite_existing);
    return true;
  }();
  (void)once;
  const std::string text(reinterpret_cast<const char*>(data), size);
  const std::size_t cut = text.find("\n--\n");
  const std::string labels = text.substr(0, cut);
  const std::string train = cut == std::string::npos ? "" : text.substr(cut + 4);
  cacc::fuzz::as_file(reinterpret_cast<const std::uint8_t*>(labels.data()), labels.size(),
                      "thesis/labels.csv");
  cacc::fuzz::as_file(reinterpret_cast<const std::uint8_t*>(train.data()), train.size(),
                      "thesis/Train.csv");
  return cacc::fuzz::refuse_or_read([&] {
    const auto d = cacc::data::read_thesis_dataset(dir.string(), "Train", false);
    if (d.samples.size() > 4) return; // one image, read at most a few times
    (void)cacc::data::load_profiles(d, *cacc::dsp::profile_params_of("profile"));
  });
}
