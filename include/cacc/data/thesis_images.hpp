#pragma once
/// \file
/// Decodes and preprocesses every image of a thesis-format dataset into network inputs (tensors
/// or spectrum profiles), checking each image against its CSV row; with an InputCache, once
/// (data/input_cache.hpp).
#include "cacc/data/input_cache.hpp"
#include "cacc/data/thesis_dataset.hpp"
#include "cacc/image/io.hpp"
#include "cacc/image/preprocess.hpp"
#include "cacc/image/profile.hpp"

#include <functional>
#include <string>
#include <vector>

namespace cacc::data {

inline void check_size(const Sample& s, const cv::Mat& rgb) {
  if (s.width > 0 && (rgb.cols != s.width || rgb.rows != s.height))
    throw Error(s.path + ": image is " + std::to_string(rgb.cols) + "x" + std::to_string(rgb.rows) +
                ", its CSV row says " + std::to_string(s.width) + "x" + std::to_string(s.height));
}

/// N x size x size x 3 floats. An image that cannot be read, or whose size differs from its CSV
/// row's Width;Height, is an error naming the file. `progress(done, total)` is called now and then.
inline std::vector<float>
load_tensors(const Dataset& d, const dsp::PreprocessParams& p,
             const std::function<void(std::size_t, std::size_t)>& progress = {}) {
  const std::size_t per = std::size_t(p.size) * p.size * 3;
  std::vector<float> out(d.samples.size() * per);
  for (std::size_t i = 0; i < d.samples.size(); ++i) {
    const auto& s = d.samples[i];
    const cv::Mat rgb = image::load_rgb(s.path);
    check_size(s, rgb);
    image::preprocess(rgb, p, std::span<float>(out.data() + i * per, per));
    if (progress && (i % 256 == 0 || i + 1 == d.samples.size())) progress(i + 1, d.samples.size());
  }
  return out;
}

/// N x 1 x 129 x p.channels() floats: each image's spectrum profile, recovered from its pixels.
inline std::vector<float>
load_profiles(const Dataset& d, const dsp::ProfileParams& p,
              const std::function<void(std::size_t, std::size_t)>& progress = {}) {
  const std::size_t per = std::size_t(dsp::profile_bins) * p.channels();
  std::vector<float> out(d.samples.size() * per);
  for (std::size_t i = 0; i < d.samples.size(); ++i) {
    const auto& s = d.samples[i];
    const cv::Mat rgb = image::load_rgb(s.path);
    check_size(s, rgb);
    image::image_profile(rgb, p, out.data() + i * per, s.path);
    if (progress && (i % 256 == 0 || i + 1 == d.samples.size())) progress(i + 1, d.samples.size());
  }
  return out;
}

using Progress = std::function<void(std::size_t, std::size_t)>;

/// load_tensors through `cache`: decoded (and `progress` called) only when the cache has no entry
/// for these images and this preprocessing.
inline std::vector<float> load_tensors(const Dataset& d, const dsp::PreprocessParams& p,
                                       const InputCache& cache, const Progress& progress = {}) {
  const std::size_t per = std::size_t(p.size) * p.size * 3;
  return cached_inputs(
      d, "tensor " + dsp::to_string(p), per, cache, [&] { return load_tensors(d, p, progress); },
      [&](std::size_t i, float* out) {
        const cv::Mat rgb = image::load_rgb(d.samples[i].path);
        check_size(d.samples[i], rgb);
        image::preprocess(rgb, p, std::span<float>(out, per));
      });
}

/// load_profiles through `cache`.
inline std::vector<float> load_profiles(const Dataset& d, const dsp::ProfileParams& p,
                                        const InputCache& cache, const Progress& progress = {}) {
  const std::string recipe =
      "profile content=" + std::to_string(p.content) + " absolute=" + std::to_string(p.absolute) +
      " position=" + std::to_string(p.position) + " joints=" + std::to_string(p.joints) +
      " detrended=" + std::to_string(p.detrended);
  return cached_inputs(
      d, recipe, std::size_t(dsp::profile_bins) * p.channels(), cache,
      [&] { return load_profiles(d, p, progress); },
      [&](std::size_t i, float* out) {
        const cv::Mat rgb = image::load_rgb(d.samples[i].path);
        check_size(d.samples[i], rgb);
        image::image_profile(rgb, p, out, d.samples[i].path);
      });
}

} // namespace cacc::data
