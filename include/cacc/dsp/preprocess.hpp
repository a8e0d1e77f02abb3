#pragma once
/// \file
/// The preprocessing from spectrogram image to network input, shared by the OpenCV image path
/// (cacc/image/) and the direct path from a window (thesis_tensor.hpp): RGB, resize to size x size
/// with OpenCV's INTER_AREA, CLAHE on each channel (OpenCV semantics: clip limit relative to the
/// mean bin count, tiles x tiles grid), scale to [0, 1]. The thesis used skimage's resize and
/// equalize_adapthist(clip_limit=0.1); its clip 0.1 is OpenCV's 25.6 (both count against 256 bins).
#include "cacc/core/error.hpp"
#include "cacc/core/parse.hpp"

#include <cmath>
#include <cstdint>
#include <map>
#include <sstream>
#include <string>

namespace cacc::dsp {

/// How a spectrum profile's window is tapered before its FFT (profile representations only; the
/// thesis images are always matplotlib's): `nfft`, matplotlib's rule (zero-padded to 256 points,
/// then the 256-point Hann: a window of 100 samples at 1 kHz under its first 100 points, what
/// the shipped models were trained on), or `window`, a Hann over the window's own samples
/// (Specgram::segment_psd_own_taper: for rates below 1 kHz, where the first points of the 256-point
/// Hann leave 10 samples nearly all zero).
enum class Taper : std::uint8_t { nfft, window };

struct PreprocessParams {
  int size = 32;             ///< network input height and width
  bool clahe = true;         ///< false: resize and scale only
  double clip_limit = 40;    ///< OpenCV CLAHE clip limit (its default)
  int tiles = 8;             ///< CLAHE tile grid, tiles x tiles (OpenCV's default)
  Taper taper = Taper::nfft; ///< profile representations' taper
  bool operator==(const PreprocessParams&) const = default;
};

/// "size=32;clahe=1;clip_limit=40;tiles=8" (and ";taper=window" when it is): how model files and
/// datasets record it.
inline std::string to_string(const PreprocessParams& p) {
  std::ostringstream os;
  os << "size=" << p.size << ";clahe=" << (p.clahe ? 1 : 0) << ";clip_limit=" << p.clip_limit
     << ";tiles=" << p.tiles;
  if (p.taper == Taper::window) os << ";taper=window";
  return os.str();
}
/// Throws unless `p` can be applied: a size of 1..1024, 1..size CLAHE tiles a side, a finite clip
/// limit >= 0 (OpenCV divides by the tile count and the clip limit scales the histogram).
inline void check_preprocess(const PreprocessParams& p, const std::string& where) {
  if (p.size < 1 || p.size > 1024)
    throw Error(where + ": preprocess size " + std::to_string(p.size) + " is not in 1..1024");
  if (p.tiles < 1 || p.tiles > p.size)
    throw Error(where + ": CLAHE tiles " + std::to_string(p.tiles) + " is not in 1.." +
                std::to_string(p.size) + " (the image side)");
  if (!std::isfinite(p.clip_limit) || p.clip_limit < 0)
    throw Error(where + ": CLAHE clip limit " + std::to_string(p.clip_limit) +
                " is not a finite number >= 0");
}

/// Parses and checks a to_string() text; errors begin with `where` (the file that said it).
inline PreprocessParams parse_preprocess(const std::string& s,
                                         const std::string& where = "preprocess") {
  PreprocessParams p;
  std::stringstream ss(s);
  std::string item;
  const std::string what = where + ": preprocess '" + s + "'";
  while (std::getline(ss, item, ';')) {
    const auto eq = item.find('=');
    if (eq == std::string::npos) throw Error(what + ": expected key=value pairs");
    const std::string k = item.substr(0, eq), v = item.substr(eq + 1);
    const auto integer = [&] {
      const long long x = parse_integer(v, what + ": " + k);
      if (x < -1000000 || x > 1000000) throw Error(what + ": " + k + " " + v + " is out of range");
      return int(x);
    };
    if (k == "size")
      p.size = integer();
    else if (k == "clahe")
      p.clahe = integer() != 0;
    else if (k == "clip_limit")
      p.clip_limit = parse_real(v, what + ": " + k);
    else if (k == "tiles")
      p.tiles = integer();
    else if (k == "taper") {
      if (v != "nfft" && v != "window")
        throw Error(what + ": taper '" + v + "' is neither nfft nor window");
      p.taper = v == "window" ? Taper::window : Taper::nfft;
    } else
      throw Error(what + ": unknown key '" + k + "'");
  }
  check_preprocess(p, where);
  return p;
}

} // namespace cacc::dsp
