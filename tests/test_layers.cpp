// One layer at a time against PyTorch, both backends; shape rules; topology strings.
#define BOOST_TEST_MODULE layers
#include "cacc/core/stage.hpp"
#include "cacc/kernels/winograd_simd.hpp"
#include "common.hpp"

using namespace cacc;

namespace {
// The worked example of docs/layer-interface.md, verbatim.
template <float Alpha>
struct LeakyReLU : cacc::ShapePreserving { // no params, same shape
  static constexpr std::string_view kind = "leaky_relu";
  static constexpr cacc::LayerInfo info{}; // nothing to fuse: runs as its own stage
  static std::string canonical() { return "leaky_relu"; }

  template <class Ctx>
  struct stage : cacc::StageBase<Ctx> { // layouts and output buffer
    using cacc::StageBase<Ctx>::I, cacc::StageBase<Ctx>::O, cacc::StageBase<Ctx>::out;
    void run(const float* in) noexcept {
      for (int y = 0; y < I.h; ++y)
        for (int x = 0; x < I.w; ++x)
          for (int c = 0; c < I.c; ++c) {
            const float v = in[I.at(y, x) + c];
            out[O.at(y, x) + c] = v > 0 ? v : Alpha * v;
          }
    }
  };
};
} // namespace

BOOST_AUTO_TEST_SUITE(layers)

BOOST_AUTO_TEST_CASE(custom_layer_leaky_relu) {
  // A 1x1 conv makes (x, -x) per pixel; LeakyReLU(0.1) then keeps positives, scales negatives.
  using S = Sequential<Input<2, 2, 1>, Conv2D<2, 1>, LeakyReLU<0.1f>, Flatten>;
  auto w = Weights::zeros(S::topology());
  w.layers[0].arrays[0] = {1.0f, -1.0f};
  const std::vector<float> x = {-1, 2, -3, 4};
  const std::vector<float> want = {-0.1f, 1, 2, -0.2f, -0.3f, 3, 4, -0.4f}; // by hand
  BOOST_TEST(test::max_abs_diff(test::run_model<S, DefaultBackend>(w, x), want) < 1e-6f);
  BOOST_TEST(test::max_abs_diff(test::run_model<S, Scalar>(w, x), want) < 1e-6f);
  BOOST_TEST(S::topology().str() == "input(2,2,1);conv2d(2,1,linear);leaky_relu;flatten");
  // The documentation's network builds and runs.
  using Doc = Sequential<Input<8, 8, 4>, Conv2D<16, 3>, LeakyReLU<0.1f>, MaxPool2D<2>, Flatten,
                         Dense<3>, Softmax>;
  const auto y = test::run_model<Doc, DefaultBackend>(Weights::zeros(Doc::topology()),
                                                      std::vector<float>(256, 0.5f));
  for (float p : y) BOOST_TEST(std::abs(p - 1.0f / 3) < 1e-6f); // zero weights: uniform
}

BOOST_AUTO_TEST_CASE(conv3x3) {
  test::check_against_reference<Sequential<Input<7, 9, 5>, Conv2D<6, 3>>>("layer_conv3");
}
namespace {
/// Whether layer L of S runs as Winograd F(2 x 2, 3 x 3) on backend B.
template <class S, class B, int L>
constexpr bool winograd_layer() {
  using N = Network<S, B>;
  return kernels::winograd::applies<N::plan.in[L], N::plan.out[L], 3, 3, B::lanes>();
}
template <class S, class... More>
void check_winograd(const std::string& name) {
#if XSIMD_WITH_AVX2
  test::check_against_reference<S, test::Avx2Backend, test::Sse2Backend, More...>(name);
#else
  test::check_against_reference<S, test::Sse2Backend, More...>(name);
#endif
}
} // namespace

// Winograd F(2 x 2, 3 x 3) against PyTorch on every SIMD backend the build can run (the scalar
// backend, always direct, is compared too): channels that are no SIMD multiple, a fused
// BatchNorm after a ReLU, tiles 5 x 3.
BOOST_AUTO_TEST_CASE(conv3x3_winograd) {
  using S = Sequential<Input<6, 10, 20>, Conv2D<24, 3>, Conv2D<40, 3, Act::relu>, BatchNorm>;
  // The network's input is compact (a stride of 20 floats, no multiple of 8 or 16): with 8 or 16
  // lanes its first conv runs directly.
  static_assert(DefaultBackend::lanes % 8 != 0 || !winograd_layer<S, DefaultBackend, 0>());
  static_assert(winograd_layer<S, DefaultBackend, 1>() &&
                winograd_layer<S, test::Sse2Backend, 1>());
  check_winograd<S>("layer_conv3_winograd");
}
// A layer cut into several blocks of tile rows, with a folded BatchNorm.
BOOST_AUTO_TEST_CASE(conv3x3_winograd_blocks) {
  using S = Sequential<Input<12, 12, 128>, Conv2D<48, 3>, BatchNorm, Flatten, Dense<10>>;
  using N = Network<S, DefaultBackend>;
  static_assert(winograd_layer<S, DefaultBackend, 0>());
  constexpr auto p =
      kernels::winograd::plan<N::plan.in[0], N::plan.out[0], DefaultBackend::lanes>();
  static_assert(p.rows == 2 && p.tiles == 12, "6 tile rows in blocks of 2");
  check_winograd<S>("layer_conv3_winograd_blocks");
}
// The filter transform G g G^T of a kernel of small integers, computed here by hand.
BOOST_AUTO_TEST_CASE(winograd_filter_transform_by_hand) {
  // g = [[1, 2, 3], [4, 5, 6], [7, 8, 9]] for one input and one output channel.
  const float g[9] = {1, 2, 3, 4, 5, 6, 7, 8, 9};
  float u[16];
  kernels::winograd::transform_filter(g, 1, 1, u);
  // G g G^T: row 1 of G g is (g0 + g1 + g2) / 2 = (6, 7.5, 9); its column transform gives
  // (6, 11.25, 3.75, 9). Corners are g's corners.
  BOOST_TEST(u[0] == 1.0f);
  BOOST_TEST(u[3] == 3.0f);
  BOOST_TEST(u[12] == 7.0f);
  BOOST_TEST(u[15] == 9.0f);
  BOOST_TEST(u[4] == 6.0f);
  BOOST_TEST(u[5] == 11.25f);
  BOOST_TEST(u[6] == 3.75f);
  BOOST_TEST(u[7] == 9.0f);
}
BOOST_AUTO_TEST_CASE(conv5x5_relu) {
  test::check_against_reference<Sequential<Input<6, 5, 3>, Conv2D<20, 5, Act::relu>>>(
      "layer_conv5_relu");
}
BOOST_AUTO_TEST_CASE(conv1x1) {
  test::check_against_reference<Sequential<Input<4, 3, 17>, Conv2D<33, 1>>>("layer_conv1");
}
BOOST_AUTO_TEST_CASE(dense_relu) {
  test::check_against_reference<Sequential<Input<1, 1, 37>, Dense<21, Act::relu>>>("layer_dense");
}
BOOST_AUTO_TEST_CASE(batchnorm) {
  test::check_against_reference<Sequential<Input<4, 5, 6>, BatchNorm>>("layer_batchnorm");
}
BOOST_AUTO_TEST_CASE(maxpool2) {
  test::check_against_reference<Sequential<Input<7, 9, 5>, MaxPool2D<2>>>("layer_maxpool");
}
BOOST_AUTO_TEST_CASE(maxpool3_vectorised) {
  test::check_against_reference<Sequential<Input<7, 9, 32>, MaxPool2D<3>>>("layer_maxpool3");
}
BOOST_AUTO_TEST_CASE(relu) {
  test::check_against_reference<Sequential<Input<3, 4, 5>, ReLU>>("layer_relu");
}
BOOST_AUTO_TEST_CASE(flatten_is_channels_last) {
  test::check_against_reference<Sequential<Input<3, 3, 5>, Flatten, Dense<4>>>(
      "layer_flatten_dense");
}
BOOST_AUTO_TEST_CASE(softmax) {
  test::check_against_reference<Sequential<Input<1, 1, 7>, Softmax>>("layer_softmax");
}

BOOST_AUTO_TEST_CASE(conv1d_k5_relu) {
  test::check_against_reference<Sequential<Input<1, 17, 3>, Conv1D<8, 5, Act::relu>>>(
      "layer_conv1d");
}
BOOST_AUTO_TEST_CASE(conv1d_k3) {
  test::check_against_reference<Sequential<Input<1, 9, 6>, Conv1D<5, 3>>>("layer_conv1d_k3");
}
BOOST_AUTO_TEST_CASE(maxpool1d_odd_width) {
  test::check_against_reference<Sequential<Input<1, 13, 5>, MaxPool1D<2>>>("layer_maxpool1d");
}
BOOST_AUTO_TEST_CASE(global_average_pool) {
  test::check_against_reference<Sequential<Input<1, 11, 6>, GlobalAveragePool>>("layer_global_avg");
}
BOOST_AUTO_TEST_CASE(global_max_pool_2d) {
  test::check_against_reference<Sequential<Input<3, 4, 5>, GlobalMaxPool>>("layer_global_max");
}
BOOST_AUTO_TEST_CASE(global_avg_max_pool_concatenates_means_first) {
  test::check_against_reference<Sequential<Input<1, 10, 9>, GlobalAvgMaxPool>>(
      "layer_global_avg_max");
  // By hand: channel 0 holds 1, 2, 3, channel 1 holds -1, 5, 0.
  using S = Sequential<Input<1, 3, 2>, GlobalAvgMaxPool>;
  const std::vector<float> x = {1, -1, 2, 5, 3, 0};
  const std::vector<float> want = {2, 4.0f / 3, 3, 5};
  BOOST_TEST(
      test::max_abs_diff(test::run_model<S, DefaultBackend>(Weights::zeros(S::topology()), x),
                         want) < 1e-6f);
}

BOOST_AUTO_TEST_CASE(one_d_shapes_and_keras_kernel_layout) {
  using S = Sequential<Input<1, 129, 2>, Conv1D<16, 5>, MaxPool1D<2>, Conv1D<32, 3>,
                       GlobalAvgMaxPool, Dense<3>>;
  static_assert(std::is_same_v<S::shape<2>, Shape<1, 64, 16>>);
  static_assert(std::is_same_v<S::shape<4>, Shape<1, 1, 64>>);
  const auto t = S::topology();
  BOOST_TEST(t.str() == "input(1,129,2);conv1d(16,5,linear);maxpool1d(2);conv1d(32,3,linear);"
                        "global_avg_max_pool;dense(3,linear)");
  BOOST_TEST(t.layers[0].params[0].dims == (std::vector<std::size_t>{5, 2, 16}));
  BOOST_TEST(t.group_name(3) == "03_global_avg_max_pool");
  BOOST_TEST(S::flops() == 2.0 * (129 * 16 * 5 * 2 + 64 * 32 * 3 * 16 + 64 * 3));
}

BOOST_AUTO_TEST_CASE(shapes_are_derived) {
  using S =
      Sequential<Input<28, 20, 1>, Conv2D<8, 3>, MaxPool2D<2>, MaxPool2D<3>, Flatten, Dense<7>>;
  static_assert(std::is_same_v<S::shape<1>, Shape<28, 20, 8>>);
  static_assert(std::is_same_v<S::shape<2>, Shape<14, 10, 8>>);
  static_assert(std::is_same_v<S::shape<3>, Shape<4, 3, 8>>);
  static_assert(std::is_same_v<S::shape<4>, Shape<1, 1, 96>>);
  static_assert(std::is_same_v<S::output_shape, Shape<1, 1, 7>>);
  const auto t = S::topology();
  BOOST_TEST(t.str() ==
             "input(28,20,1);conv2d(8,3,linear);maxpool2d(2);maxpool2d(3);flatten;dense(7,linear)");
  BOOST_TEST(t.group_name(4) == "04_dense");
  BOOST_TEST(t.layers[0].params[0].dims == (std::vector<std::size_t>{3, 3, 1, 8}));
  BOOST_TEST(t.layers[4].params[0].dims == (std::vector<std::size_t>{96, 7}));
}

BOOST_AUTO_TEST_CASE(dropout_rate_is_canonical) {
  BOOST_TEST(Dropout<0.2f>::canonical() == "dropout(0.2)");
  BOOST_TEST(Dropout<0.25f>::canonical() == "dropout(0.25)");
}

BOOST_AUTO_TEST_CASE(network_rejects_weights_of_wrong_size) {
  using S = Sequential<Input<4, 4, 2>, Conv2D<3, 3>>;
  auto w = Weights::zeros(S::topology());
  w.layers[0].arrays[0].pop_back();
  BOOST_CHECK_THROW((Network<S>(w)), Error);
  w = Weights::zeros(S::topology());
  w.layers[0].arrays[1][0] = std::nanf("");
  BOOST_CHECK_THROW((Network<S>(w)), Error);
}

BOOST_AUTO_TEST_SUITE_END()
