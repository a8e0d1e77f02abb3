// Compiled with -Wconversion -Wshadow -Werror (tests/CMakeLists.txt): the inference engine's own
// headers (core, kernels, layers) instantiated for both backends on both shipped families, so
// any implicit narrowing or shadowing in them stops the build.
#include "cacc/inference.hpp"
#include "cacc/models/profile.hpp"
#include "cacc/models/thesis.hpp"

#include <array>

template <class Net, class Backend>
float run() {
  auto net = cacc::make_network<Net, Backend>(cacc::Weights::zeros(Net::topology()));
  static std::array<float, Net::input_shape::size> x{};
  std::array<float, Net::output_shape::size> y{};
  net->forward(x, y);
  return y[0];
}

int main() {
  using T = cacc::models::ThesisNet;
  using P = cacc::models::ProfileNet;
  const float s = run<T, cacc::Simd<>>() + run<P, cacc::Simd<>>() + run<T, cacc::Scalar>() +
                  run<P, cacc::Scalar>();
  return s > 0 ? 0 : 1;
}
