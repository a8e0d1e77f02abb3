// libFuzzer target: PNG input (cacc-predict's images, a thesis dataset's files): decoded, then
// read as a thesis image (its spectrum profile) and preprocessed as ThesisNet's input.
#include "cacc/dsp/profile.hpp"
#include "cacc/image/io.hpp"
#include "cacc/image/preprocess.hpp"
#include "cacc/image/profile.hpp"
#include "fuzz_common.hpp"

#include <vector>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string path = cacc::fuzz::as_file(data, size, "image.png");
  return cacc::fuzz::refuse_or_read([&] {
    const cv::Mat rgb = cacc::image::load_rgb(path);
    const auto p = *cacc::dsp::profile_params_of("profile");
    std::vector<float> profile(std::size_t(cacc::dsp::profile_bins) * p.channels());
    cacc::image::image_profile(rgb, p, profile.data(), path);
    const cacc::dsp::PreprocessParams pp;
    std::vector<float> x(std::size_t(pp.size) * pp.size * 3);
    cacc::image::preprocess(rgb, pp, x);
  });
}
