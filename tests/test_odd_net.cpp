// 28x20x1 input, 5 classes, channel counts that are no multiple of the SIMD width, odd pooling,
// and every BatchNorm fusion the planner knows, against PyTorch.
#include "common.hpp"

using namespace cacc;
using Odd = Sequential<Input<28, 20, 1>,                                        //
                       Conv2D<8, 3, Act::relu>, BatchNorm, MaxPool2D<2>,        //
                       Conv2D<12, 5>, BatchNorm, ReLU, MaxPool2D<2>,            //
                       BatchNorm, ReLU, Conv2D<20, 3, Act::relu>, MaxPool2D<2>, //
                       Flatten, Dense<10, Act::relu>, BatchNorm, Dropout<0.25f>, Dense<5>, Softmax>;

BOOST_AUTO_TEST_SUITE(odd_net)

BOOST_AUTO_TEST_CASE(plan_uses_every_fusion) {
  constexpr auto& p = Network<Odd>::plan;
  BOOST_TEST(p.fusion[0].bn_epi == 1);        // conv-relu-BN: epilogue
  BOOST_TEST(p.fusion[3].bn_fold == 4);       // conv-BN: folded into the kernel
  BOOST_TEST((p.fusion[3].act == Act::relu)); // ... and the ReLU after it fused
  BOOST_TEST(!p.alias[7]);                    // BN after a pool stands alone
  BOOST_TEST(!p.alias[8]);                    // so does the ReLU after it
  BOOST_TEST(!p.alias[11]);                   // Flatten copies: 20 channels are stored padded to 32
  BOOST_TEST(p.fusion[15].bn_in == 13); // BN before dense (through dropout): folded into its input
  BOOST_TEST(Odd::shape<11>::h == 3);   // 7x5 pooled by 2 rounds down
  BOOST_TEST(Odd::shape<11>::w == 2);
}

BOOST_AUTO_TEST_CASE(probabilities_match_pytorch) {
#if XSIMD_WITH_AVX2
  test::check_against_reference<Odd, test::Avx2Backend, test::Sse2Backend>("odd_net");
#else
  test::check_against_reference<Odd, test::Sse2Backend>("odd_net");
#endif
}

BOOST_AUTO_TEST_CASE(logits_match_pytorch) { test::check_logits<Odd>("odd_net"); }

BOOST_AUTO_TEST_SUITE_END()
