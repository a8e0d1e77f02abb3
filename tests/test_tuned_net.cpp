// The thesis's tuned variant (64 filters everywhere, dense 64) against PyTorch.
#include "common.hpp"

using namespace cacc;
using Net = models::TunedNet;

BOOST_AUTO_TEST_SUITE(tuned_net)

BOOST_AUTO_TEST_CASE(probabilities_match_pytorch) {
  test::check_against_reference<Net>("tuned_net");
}

BOOST_AUTO_TEST_CASE(logits_match_pytorch) { test::check_logits<Net>("tuned_net"); }

BOOST_AUTO_TEST_CASE(four_classes_is_one_line) {
  using Net4 = models::TunedNetT<4>;
  static_assert(Net4::output_shape::c == 4);
  BOOST_TEST(Net4::topology().layers.back().out.c == 4);
}

BOOST_AUTO_TEST_SUITE_END()
