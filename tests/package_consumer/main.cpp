// Built against the installed cacc: the engine with no HDF5, OpenCV or file I/O.
#include <cacc/core.hpp>

#include <array>
#include <cstdio>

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
  return (p[0] > 0.333f && p[0] < 0.334f) ? 0 : 1;
}
