#pragma once
/// \file
/// A fast path for the PNGs cacc reads most: 8-bit RGB or RGBA, not interlaced, no colour
/// management chunks (matplotlib's spectrograms, the thesis's 3 402 among them). Inflated by
/// libdeflate, unfiltered here.
///
/// Why hand-written: those images are ~2.4 KB of deflate for ~1 MB of pixels, and zlib's inflate
/// (under libpng and libspng alike; neither can use libdeflate as Debian builds them) spends
/// 3.4 ms of libpng's 3.6 ms per image on the long matches; libdeflate inflates them in 0.1 ms.
/// Everything else about PNG (palettes, grey, 16 bits, interlacing, tRNS, gAMA/cHRM/sRGB/iCCP,
/// unknown chunks) stays with libpng: decode_png_fast returns false for those and io.hpp uses
/// libpng's simplified API, whose pixels these equal (tests/test_dsp: fixtures of every filter
/// type written by an independent encoder, and the thesis images).
#include "cacc/core/error.hpp"

#include <libdeflate.h>
#include <opencv2/core.hpp>

#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <string>
#include <vector>

namespace cacc::image::detail {

inline std::uint32_t be32(const unsigned char* p) noexcept {
  return std::uint32_t(p[0]) << 24 | std::uint32_t(p[1]) << 16 | std::uint32_t(p[2]) << 8 | p[3];
}

/// Undoes one row's filter in place: `row` holds the filtered bytes, `up` the previous row's
/// decoded bytes (zeros for the first), `bpp` bytes per pixel. False for an unknown filter.
inline bool unfilter_row(unsigned char filter, unsigned char* row, const unsigned char* up,
                         std::size_t n, std::size_t bpp) noexcept {
  switch (filter) {
  case 0:
    return true;
  case 1:
    for (std::size_t x = bpp; x < n; ++x)
      row[x] = static_cast<unsigned char>(row[x] + row[x - bpp]);
    return true;
  case 2:
    for (std::size_t x = 0; x < n; ++x) row[x] = static_cast<unsigned char>(row[x] + up[x]);
    return true;
  case 3:
    for (std::size_t x = 0; x < bpp; ++x)
      row[x] = static_cast<unsigned char>(row[x] + (up[x] >> 1));
    for (std::size_t x = bpp; x < n; ++x)
      row[x] = static_cast<unsigned char>(row[x] + ((unsigned(row[x - bpp]) + up[x]) >> 1));
    return true;
  case 4:
    for (std::size_t x = 0; x < bpp; ++x) row[x] = static_cast<unsigned char>(row[x] + up[x]);
    for (std::size_t x = bpp; x < n; ++x) {
      const int a = row[x - bpp], b = up[x], c = up[x - bpp];
      const int pa = std::abs(b - c), pb = std::abs(a - c), pc = std::abs(a + b - 2 * c);
      const int pred = pa <= pb && pa <= pc ? a : pb <= pc ? b : c;
      row[x] = static_cast<unsigned char>(row[x] + pred);
    }
    return true;
  default:
    return false;
  }
}

/// Decodes `bytes` (a whole PNG file, signature checked by the caller) into `rgb` (CV_8UC3, RGB
/// order, alpha dropped) when the file is one the fast path takes; returns false, touching
/// nothing, for any other PNG. A file it takes but cannot decode (bad CRC, broken deflate
/// stream, wrong size, unknown filter) is an Error naming `path`.
inline bool decode_png_fast(const std::string& path, const std::vector<unsigned char>& bytes,
                            cv::Mat& rgb) {
  const auto bad = [&](const std::string& why) {
    return Error(path + ": not a readable image (" + why + ")");
  };
  std::size_t p = 8;
  std::uint32_t w = 0, h = 0;
  int channels = 0;
  std::vector<unsigned char> idat;
  bool ended = false;
  while (!ended) {
    if (p + 12 > bytes.size()) throw bad("truncated chunk");
    const std::uint32_t len = be32(&bytes[p]);
    if (len > bytes.size() - p - 12) throw bad("truncated chunk");
    const unsigned char* type = &bytes[p + 4];
    const unsigned char* data = &bytes[p + 8];
    const std::uint32_t crc = be32(data + len);
    if (std::uint32_t(libdeflate_crc32(0, type, len + 4)) != crc) throw bad("chunk CRC mismatch");
    const std::string t(reinterpret_cast<const char*>(type), 4);
    if (p == 8) {
      if (t != "IHDR" || len != 13) throw bad("no IHDR chunk first");
      w = be32(data), h = be32(data + 4);
      const int depth = data[8], colour = data[9], method = data[10], filtering = data[11],
                interlace = data[12];
      if (depth != 8 || (colour != 2 && colour != 6) || interlace != 0) return false;
      if (method != 0 || filtering != 0) throw bad("unknown compression or filter method");
      if (w == 0 || h == 0 || w > 16384 || h > 16384)
        throw Error(path + ": image size " + std::to_string(w) + "x" + std::to_string(h) +
                    " is not in 1..16384");
      channels = colour == 6 ? 4 : 3;
    } else if (t == "IDAT") {
      idat.insert(idat.end(), data, data + len);
    } else if (t == "IEND") {
      ended = true;
    } else if (t != "tEXt" && t != "zTXt" && t != "iTXt" && t != "pHYs" && t != "tIME") {
      return false; // colour management, transparency, anything unknown: libpng's
    }
    p += 12 + std::size_t(len);
  }
  if (idat.empty()) throw bad("no image data");
  const std::size_t stride = std::size_t(w) * std::size_t(channels);
  std::vector<unsigned char> raw((stride + 1) * h);
  struct Free {
    void operator()(libdeflate_decompressor* d) const { libdeflate_free_decompressor(d); }
  };
  thread_local std::unique_ptr<libdeflate_decompressor, Free> inflater(
      libdeflate_alloc_decompressor());
  if (!inflater) throw Error(path + ": out of memory for the PNG decompressor");
  std::size_t got = 0;
  const auto r = libdeflate_zlib_decompress(inflater.get(), idat.data(), idat.size(), raw.data(),
                                            raw.size(), &got);
  if (r != LIBDEFLATE_SUCCESS || got != raw.size())
    throw bad(r == LIBDEFLATE_SUCCESS || r == LIBDEFLATE_SHORT_OUTPUT
                  ? "image data of the wrong size"
                  : "corrupt image data");
  cv::Mat out(int(h), int(w), CV_8UC3);
  std::vector<unsigned char> zeros(stride, 0);
  const unsigned char* up = zeros.data();
  for (std::uint32_t y = 0; y < h; ++y) {
    unsigned char* row = raw.data() + std::size_t(y) * (stride + 1);
    if (!unfilter_row(row[0], row + 1, up, stride, std::size_t(channels)))
      throw bad("unknown row filter " + std::to_string(row[0]));
    unsigned char* o = out.ptr<unsigned char>(int(y));
    if (channels == 3) {
      std::memcpy(o, row + 1, stride);
    } else {
      const unsigned char* s = row + 1;
      for (std::uint32_t x = 0; x < w; ++x, s += 4, o += 3) o[0] = s[0], o[1] = s[1], o[2] = s[2];
    }
    up = row + 1;
  }
  rgb = std::move(out);
  return true;
}

} // namespace cacc::image::detail
