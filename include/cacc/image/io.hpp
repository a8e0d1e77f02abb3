#pragma once
/// \file
/// PNG in and out (libdeflate or libpng reads, OpenCV writes), failing with one clear line (the
/// file's name and what is wrong).
#include "cacc/core/error.hpp"
#include "cacc/image/png_fast.hpp"
#include "cacc/io/atomic.hpp"

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <png.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

namespace cacc::image {

namespace detail {
/// A PNG through libpng's simplified API, which reports every problem in `png_image::message`
/// instead of printing it: OpenCV's decoder let libpng write its own "libpng error: ..." line to
/// stderr before cacc's (and tried other formats' decoders, which printed theirs). Hand-written
/// only for that; the pixels are the same as OpenCV's (checked on all 3 402 thesis images).
inline cv::Mat load_png_rgb(const std::string& path, const std::vector<unsigned char>& bytes) {
  png_image img{};
  img.version = PNG_IMAGE_VERSION;
  struct Free {
    png_image* p;
    ~Free() { png_image_free(p); }
  } free_at_exit{&img};
  if (!png_image_begin_read_from_memory(&img, bytes.data(), bytes.size()))
    throw Error(path + ": not a readable image (" + img.message + ")");
  if (img.format & PNG_FORMAT_FLAG_LINEAR) throw Error(path + ": not an 8-bit image");
  if (img.width == 0 || img.height == 0 || img.width > 16384 || img.height > 16384)
    throw Error(path + ": image size " + std::to_string(img.width) + "x" +
                std::to_string(img.height) + " is not in 1..16384");
  // RGBA keeps the colour values as stored (an RGB output would composite alpha).
  img.format = PNG_FORMAT_RGBA;
  cv::Mat rgba(int(img.height), int(img.width), CV_8UC4);
  if (!png_image_finish_read(&img, nullptr, rgba.data, 0, nullptr))
    throw Error(path + ": not a readable image (" + img.message + ")");
  cv::Mat rgb;
  cv::cvtColor(rgba, rgb, cv::COLOR_RGBA2RGB);
  return rgb;
}
} // namespace detail

/// Reads an 8-bit PNG (RGBA, RGB, grey or palette) as RGB: plain 8-bit RGB and RGBA files
/// through the fast path (png_fast.hpp), every other one through libpng. Throws cacc::Error
/// naming the file.
inline cv::Mat load_rgb(const std::string& path) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) throw Error(path + ": no such file");
  std::vector<unsigned char> bytes;
  {
    std::ifstream in(path, std::ios::binary);
    bytes.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
    if (!in && !in.eof()) throw Error(path + ": cannot read");
  }
  static constexpr unsigned char signature[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
  if (bytes.size() < 8 || !std::equal(signature, signature + 8, bytes.begin()))
    throw Error(path + ": not a readable image (not a PNG file)");
  if (cv::Mat rgb; detail::decode_png_fast(path, bytes, rgb)) return rgb;
  return detail::load_png_rgb(path, bytes);
}

/// Writes an RGB or RGBA image as PNG, atomically (temporary file, then rename).
inline void write_png(const std::string& path, const cv::Mat& rgb_or_rgba) {
  cv::Mat bgr;
  if (rgb_or_rgba.channels() == 4)
    cv::cvtColor(rgb_or_rgba, bgr, cv::COLOR_RGBA2BGRA);
  else if (rgb_or_rgba.channels() == 3)
    cv::cvtColor(rgb_or_rgba, bgr, cv::COLOR_RGB2BGR);
  else
    bgr = rgb_or_rgba;
  std::vector<unsigned char> bytes;
  if (!cv::imencode(".png", bgr, bytes)) throw Error(path + ": cannot encode PNG");
  io::write_text_atomically(path, [&](std::ostream& os) {
    os.write(reinterpret_cast<const char*>(bytes.data()), std::streamsize(bytes.size()));
  });
}

} // namespace cacc::image
