// ProfileNet (the 1-D spectrum-profile network), ProfileAbsNet, ProfileArmNet and
// ProfileArmDetrendNet against PyTorch, every backend.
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

// The same family with the absolute-level channel (3 channels) and with the whole arm (8 channels,
// 32 filters in both convolutions): their own PyTorch fixtures.
template <class N>
void check_family_member(const char* name) {
#if XSIMD_WITH_AVX2
  test::check_against_reference<N, test::Avx2Backend, test::Sse2Backend>(name);
#else
  test::check_against_reference<N, test::Sse2Backend>(name);
#endif
  test::check_logits<N>(name);
}

BOOST_AUTO_TEST_CASE(profile_abs_net_matches_pytorch) {
  static_assert(std::is_same_v<models::ProfileAbsNet::input_shape, Shape<1, 129, 3>>);
  check_family_member<models::ProfileAbsNet>("profile_abs_net");
}

BOOST_AUTO_TEST_CASE(profile_arm_net_matches_pytorch) {
  using Arm = models::ProfileArmNet;
  static_assert(std::is_same_v<Arm::input_shape, Shape<1, 129, 8>>);
  static_assert(std::is_same_v<Arm::shape<6>, Shape<1, 1, 64>>);
  // 2 * (129*32*5*8 + 64*32*5*32 + 64*32 + 32*3), by hand
  BOOST_TEST(Arm::flops() == 2.0 * (129 * 32 * 5 * 8 + 64 * 32 * 5 * 32 + 64 * 32 + 32 * 3));
  check_family_member<Arm>("profile_arm_net");
}

BOOST_AUTO_TEST_CASE(profile_arm_detrend_net_matches_pytorch) {
  using Arm = models::ProfileArmDetrendNet;
  static_assert(std::is_same_v<Arm::input_shape, Shape<1, 129, 15>>);
  check_family_member<Arm>("profile_arm_detrend_net");
}

BOOST_AUTO_TEST_SUITE_END()
