#pragma once
/// \file
/// The preprocessing from spectrogram image to network input, shared by the OpenCV image path
/// (cacc/image/) and the direct path from a window (thesis_tensor.hpp): RGB, resize to size x size
/// with OpenCV's INTER_AREA, CLAHE on each channel (OpenCV semantics: clip limit relative to the
/// mean bin count, tiles x tiles grid), scale to [0, 1]. The thesis used skimage's resize and
/// equalize_adapthist(clip_limit=0.1); its clip 0.1 is OpenCV's 25.6 (both count against 256 bins).
namespace cacc::dsp {

struct PreprocessParams {
  int size = 32;          ///< network input height and width
  bool clahe = true;      ///< false: resize and scale only
  double clip_limit = 40; ///< OpenCV CLAHE clip limit (its default)
  int tiles = 8;          ///< CLAHE tile grid, tiles x tiles (OpenCV's default)
};

} // namespace cacc::dsp
