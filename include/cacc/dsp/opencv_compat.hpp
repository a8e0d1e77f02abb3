#pragma once
/// \file
/// OpenCV's INTER_AREA weights and 8-bit CLAHE, re-implemented without OpenCV so the real-time path
/// can make exactly the tensor the image path makes (tests compare both against OpenCV itself).
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <utility>
#include <vector>

// OpenCV's own build evaluates these float expressions without fused multiply-adds; contracting
// them (GCC does by default when FMA is available) changes roundings, so keep them apart.
#if defined(__GNUC__) && !defined(__clang__)
#define CACC_NO_FP_CONTRACT __attribute__((optimize("fp-contract=off")))
#else
#define CACC_NO_FP_CONTRACT
#endif

namespace cacc::dsp::opencv {

/// OpenCV's computeResizeAreaTab for one axis: for each destination index, the source indices and
/// weights (the weights of a destination sum to 1).
inline std::vector<std::vector<std::pair<int, double>>> area_weights(int ssize, int dsize) {
  std::vector<std::vector<std::pair<int, double>>> tab(static_cast<std::size_t>(dsize));
  const double scale = double(ssize) / dsize;
  for (int dx = 0; dx < dsize; ++dx) {
    const double fsx1 = dx * scale, fsx2 = fsx1 + scale;
    const double cell = std::min(scale, ssize - fsx1);
    int sx1 = int(std::ceil(fsx1)), sx2 = int(std::floor(fsx2));
    sx2 = std::min(sx2, ssize - 1);
    sx1 = std::min(sx1, sx2);
    auto& t = tab[std::size_t(dx)];
    if (sx1 - fsx1 > 1e-3) t.emplace_back(sx1 - 1, (sx1 - fsx1) / cell);
    for (int sx = sx1; sx < sx2; ++sx) t.emplace_back(sx, 1.0 / cell);
    if (fsx2 - sx2 > 1e-3) t.emplace_back(sx2, std::min(std::min(fsx2 - sx2, 1.0), cell) / cell);
  }
  return tab;
}

/// cv::saturate_cast<uchar>(float): round half to even, clamp.
inline std::uint8_t saturate_u8(float v) noexcept {
  const long r = std::lrint(v);
  return std::uint8_t(r < 0 ? 0 : r > 255 ? 255 : r);
}

/// CLAHE of an 8-bit image whose columns are all equal (every row one value), h rows by w columns,
/// exactly as cv::CLAHE (clip limit, tiles_x x tiles_y grid, reflect-101 padding when the tiles do
/// not divide the image). `col` holds the h row values; `out` gets h x w values, row-major.
/// `lut` is scratch of tiles_y * 256 bytes (tiles in one tile row share their histogram).
CACC_NO_FP_CONTRACT inline void clahe_constant_columns(const std::uint8_t* col, int h, int w,
                                                       int tiles_x, int tiles_y, double clip_limit,
                                                       std::uint8_t* lut,
                                                       std::uint8_t* out) noexcept {
#ifdef __clang__
#pragma STDC FP_CONTRACT OFF
#endif
  const int hx = h % tiles_y == 0 && w % tiles_x == 0 ? h : h + tiles_y - h % tiles_y;
  const int wx = h % tiles_y == 0 && w % tiles_x == 0 ? w : w + tiles_x - w % tiles_x;
  const int th = hx / tiles_y, tw = wx / tiles_x, total = th * tw;
  auto ext_row = [&](int r) { return r < h ? r : 2 * (h - 1) - r; }; // BORDER_REFLECT_101
  const float lut_scale = 255.0f / float(total);
  int limit = 0;
  if (clip_limit > 0.0) limit = std::max(int(clip_limit * total / 256), 1);

  for (int ty = 0; ty < tiles_y; ++ty) {
    int hist[256] = {};
    for (int r = ty * th; r < (ty + 1) * th; ++r) hist[col[ext_row(r)]] += tw;
    if (limit > 0) {
      int clipped = 0;
      for (int& v : hist)
        if (v > limit) clipped += v - limit, v = limit;
      const int batch = clipped / 256;
      int residual = clipped - batch * 256;
      for (int& v : hist) v += batch;
      if (residual != 0) {
        const int step = std::max(256 / residual, 1);
        for (int i = 0; i < 256 && residual > 0; i += step, --residual) ++hist[i];
      }
    }
    int sum = 0;
    for (int i = 0; i < 256; ++i) {
      sum += hist[i];
      lut[ty * 256 + i] = saturate_u8(float(sum) * lut_scale);
    }
  }

  const float inv_tw = 1.0f / float(tw), inv_th = 1.0f / float(th);
  for (int y = 0; y < h; ++y) {
    const float tyf = float(y) * inv_th - 0.5f;
    int ty1 = int(std::floor(tyf));
    int ty2 = ty1 + 1;
    const float ya = tyf - float(ty1), ya1 = 1.0f - ya;
    ty1 = std::max(ty1, 0);
    ty2 = std::min(ty2, tiles_y - 1);
    const float l1 = lut[ty1 * 256 + col[y]], l2 = lut[ty2 * 256 + col[y]];
    for (int x = 0; x < w; ++x) {
      const float txf = float(x) * inv_tw - 0.5f;
      const float xa = txf - std::floor(txf), xa1 = 1.0f - xa;
      // Same expression as OpenCV's (tiles of one tile row share l1, l2).
      const float res = (l1 * xa1 + l1 * xa) * ya1 + (l2 * xa1 + l2 * xa) * ya;
      out[std::size_t(y) * w + x] = saturate_u8(res);
    }
  }
}

} // namespace cacc::dsp::opencv
