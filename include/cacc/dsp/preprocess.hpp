#pragma once
/// \file
/// The preprocessing from spectrogram image to network input, shared by the OpenCV image path
/// (cacc/image/) and the direct path from a window (thesis_tensor.hpp): RGB, resize to size x size
/// with OpenCV's INTER_AREA, CLAHE on each channel (OpenCV semantics: clip limit relative to the
/// mean bin count, tiles x tiles grid), scale to [0, 1]. The thesis used skimage's resize and
/// equalize_adapthist(clip_limit=0.1); its clip 0.1 is OpenCV's 25.6 (both count against 256 bins).
#include "cacc/core/error.hpp"

#include <map>
#include <sstream>
#include <string>

namespace cacc::dsp {

struct PreprocessParams {
  int size = 32;          ///< network input height and width
  bool clahe = true;      ///< false: resize and scale only
  double clip_limit = 40; ///< OpenCV CLAHE clip limit (its default)
  int tiles = 8;          ///< CLAHE tile grid, tiles x tiles (OpenCV's default)
};

/// "size=32;clahe=1;clip_limit=40;tiles=8": how model files and datasets record it.
inline std::string to_string(const PreprocessParams& p) {
  std::ostringstream os;
  os << "size=" << p.size << ";clahe=" << (p.clahe ? 1 : 0) << ";clip_limit=" << p.clip_limit
     << ";tiles=" << p.tiles;
  return os.str();
}
inline PreprocessParams parse_preprocess(const std::string& s) {
  PreprocessParams p;
  std::stringstream ss(s);
  std::string item;
  while (std::getline(ss, item, ';')) {
    const auto eq = item.find('=');
    if (eq == std::string::npos) throw Error("preprocess '" + s + "': expected key=value pairs");
    const std::string k = item.substr(0, eq), v = item.substr(eq + 1);
    try {
      if (k == "size")
        p.size = std::stoi(v);
      else if (k == "clahe")
        p.clahe = std::stoi(v) != 0;
      else if (k == "clip_limit")
        p.clip_limit = std::stod(v);
      else if (k == "tiles")
        p.tiles = std::stoi(v);
      else
        throw Error("preprocess '" + s + "': unknown key '" + k + "'");
    } catch (const std::logic_error&) {
      throw Error("preprocess '" + s + "': bad value for " + k);
    }
  }
  return p;
}

/// What a model file's metadata (or a dataset's) says its inputs were made with; absent keys
/// mean the thesis's image and the default preprocessing.
inline PreprocessParams preprocess_of(const std::map<std::string, std::string>& metadata) {
  const auto it = metadata.find("preprocess");
  return it == metadata.end() ? PreprocessParams{} : parse_preprocess(it->second);
}
inline std::string representation_of(const std::map<std::string, std::string>& metadata) {
  const auto it = metadata.find("representation");
  return it == metadata.end() ? "thesis" : it->second;
}

} // namespace cacc::dsp
