#pragma once
/// \file
/// PNG in and out with OpenCV, failing with one clear line (the file's name and what is wrong).
#include "cacc/core/error.hpp"
#include "cacc/io/atomic.hpp"

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <filesystem>
#include <string>
#include <vector>

namespace cacc::image {

/// Reads an 8-bit image (RGBA, RGB or grey) as RGB. Throws cacc::Error naming the file.
inline cv::Mat load_rgb(const std::string& path) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) throw Error(path + ": no such file");
  cv::Mat m;
  try {
    m = cv::imread(path, cv::IMREAD_UNCHANGED);
  } catch (const cv::Exception&) {
    m.release();
  }
  if (m.empty()) throw Error(path + ": not a readable image (corrupt or truncated?)");
  if (m.depth() != CV_8U) throw Error(path + ": not an 8-bit image");
  cv::Mat rgb;
  switch (m.channels()) {
  case 1:
    cv::cvtColor(m, rgb, cv::COLOR_GRAY2RGB);
    break;
  case 3:
    cv::cvtColor(m, rgb, cv::COLOR_BGR2RGB);
    break;
  case 4:
    cv::cvtColor(m, rgb, cv::COLOR_BGRA2RGB);
    break;
  default:
    throw Error(path + ": unsupported channel count " + std::to_string(m.channels()));
  }
  return rgb;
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
