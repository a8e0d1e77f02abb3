// Built against the installed cacc with only its core and dsp components: the engine and the
// spectrum of a window, with no HDF5, OpenCV or file I/O.
#include <cacc/inference.hpp>
#include <cacc/dsp/psd.hpp>

#include <array>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <vector>

#if __has_include(<hdf5.h>) && defined(CACC_CONSUMER_EXPECT_NO_HDF5)
#error "cacc::core must not put HDF5 on the include path"
#endif

using Net = cacc::Sequential<cacc::Input<8, 8, 2>, cacc::Conv2D<16, 3, cacc::Act::relu>,
                             cacc::MaxPool2D<2>, cacc::Flatten, cacc::Dense<3>, cacc::Softmax>;

int main() {
  auto net = cacc::make_network<Net>(cacc::Weights::zeros(Net::topology()));
  std::array<float, 128> x{};
  std::array<float, 3> p{};
  net->forward(x, p);
  std::printf("%.4f %.4f %.4f\n", p[0], p[1], p[2]); // zero weights: 1/3 each
  // A 125 Hz sine sampled at 1 kHz: its PSD peaks in bin 125 / (1000 / 256) = 32.
  cacc::dsp::Specgram spec;
  std::vector<double> s(256), psd(129);
  for (std::size_t i = 0; i < s.size(); ++i)
    s[i] = std::sin(2 * std::numbers::pi * 125.0 * double(i) / 1000.0);
  spec.psd(s, psd);
  int peak = 0;
  for (int k = 1; k < 129; ++k)
    if (psd[std::size_t(k)] > psd[std::size_t(peak)]) peak = k;
  std::printf("peak bin %d\n", peak);
  return (p[0] > 0.333f && p[0] < 0.334f && peak == 32) ? 0 : 1;
}
