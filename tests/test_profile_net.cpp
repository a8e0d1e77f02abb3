// ProfileNet (the 1-D spectrum-profile network) against PyTorch, every backend.
#include "common.hpp"

using namespace cacc;
using Net = models::ProfileNet;

BOOST_AUTO_TEST_SUITE(profile_net)

BOOST_AUTO_TEST_CASE(shapes_and_flops) {
  static_assert(std::is_same_v<Net::input_shape, Shape<1, 129, 2>>);
  static_assert(std::is_same_v<Net::shape<3>, Shape<1, 64, 16>>);
  static_assert(std::is_same_v<Net::shape<6>, Shape<1, 1, 64>>);
  // 2 * (129*16*5*2 + 64*32*5*16 + 64*32 + 32*3), counted by hand: 0.2 % of ThesisNet's
  BOOST_TEST(Net::flops() == 373248.0);
}

BOOST_AUTO_TEST_CASE(plan_folds_batchnorm_into_the_convolutions) {
  constexpr auto& p = Network<Net>::plan;
  BOOST_TEST(p.fusion[0].bn_epi == 1); // conv-relu-BN: epilogue, as in ThesisNet
  BOOST_TEST(p.fusion[3].bn_epi == 4);
  BOOST_TEST(p.input.pad == 2); // a 5-tap conv reads 2 bins either side
}

BOOST_AUTO_TEST_CASE(probabilities_match_pytorch) {
#if XSIMD_WITH_AVX2
  test::check_against_reference<Net, test::Avx2Backend, test::Sse2Backend>("profile_net");
#else
  test::check_against_reference<Net, test::Sse2Backend>("profile_net");
#endif
}

BOOST_AUTO_TEST_CASE(logits_match_pytorch) { test::check_logits<Net>("profile_net"); }

BOOST_AUTO_TEST_SUITE_END()
