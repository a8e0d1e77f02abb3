#pragma once
/// \file
/// Data augmentation as the thesis's Keras ImageDataGenerator did it (rotation 10 deg, zoom 0.15,
/// width/height shift 0.1, shear 0.15, no flips), one random affine map per sample about the image
/// centre, applied with OpenCV's warpAffine (bilinear, border replicated: Keras' 'nearest' fill).
/// Each transform is switched off by setting it to 0.
#include "cacc/core/random.hpp"

#include <opencv2/imgproc.hpp>

#include <cmath>
#include <numbers>

namespace cacc::image {

struct Augment {
  double rotation_deg = 10, zoom = 0.15, shift = 0.1, shear = 0.15;
  bool any() const { return rotation_deg > 0 || zoom > 0 || shift > 0 || shear > 0; }
};

/// Transforms n samples of h x w x c floats in place.
inline void augment(float* x, std::size_t n, int h, int w, int c, const Augment& a, Rng& r) {
  cv::Mat out;
  for (std::size_t s = 0; s < n; ++s) {
    cv::Mat img(h, w, CV_32FC(c), x + s * std::size_t(h) * w * c);
    const double th = a.rotation_deg * std::numbers::pi / 180 * r.uniform(-1, 1);
    const double zx = 1 + a.zoom * r.uniform(-1, 1), zy = 1 + a.zoom * r.uniform(-1, 1);
    const double sh = a.shear * r.uniform(-1, 1);
    const double tx = a.shift * w * r.uniform(-1, 1), ty = a.shift * h * r.uniform(-1, 1);
    // Keras composes rotation, shear and zoom about the centre, then shifts.
    const double c0 = std::cos(th), s0 = std::sin(th);
    const double m00 = (c0) / zx, m01 = (-s0 + c0 * std::tan(sh)) / zy;
    const double m10 = (s0) / zx, m11 = (c0 + s0 * std::tan(sh)) / zy;
    const double cx = (w - 1) / 2.0, cy = (h - 1) / 2.0;
    cv::Mat M = (cv::Mat_<double>(2, 3) << m00, m01, cx - m00 * cx - m01 * cy + tx, m10, m11,
                 cy - m10 * cx - m11 * cy + ty);
    cv::warpAffine(img, out, M, img.size(), cv::INTER_LINEAR, cv::BORDER_REPLICATE);
    out.copyTo(img);
  }
}

} // namespace cacc::image
