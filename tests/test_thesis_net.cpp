// The thesis network against PyTorch (tests/reference/make_fixtures.py), both backends.
#include "common.hpp"

using namespace cacc;
using Net = models::ThesisNet;

BOOST_AUTO_TEST_SUITE(thesis_net)

BOOST_AUTO_TEST_CASE(shapes_and_flops) {
  static_assert(std::is_same_v<Net::output_shape, Shape<1, 1, 3>>);
  static_assert(std::is_same_v<Net::shape<17>, Shape<4, 4, 128>>);
  // 2 * (32*32*32*75 + 32*32*32*288 + 16*16*64*288 + 16*16*64*576 + 8*8*128*576 + 8*8*128*1152
  //      + 2048*128 + 128*3), counted by hand
  BOOST_TEST(Net::flops() == 80937728.0);
}

BOOST_AUTO_TEST_CASE(probabilities_match_pytorch) {
  test::check_against_reference<Net>("thesis_net");
}

BOOST_AUTO_TEST_CASE(logits_match_pytorch) { test::check_logits<Net>("thesis_net"); }

BOOST_AUTO_TEST_CASE(batched_equals_single) {
  const auto model = io::load_model(test::fixture("thesis_net.model.h5"), Net::topology());
  const auto ref = test::load_reference("thesis_net");
  auto net = make_network<Net>(model.weights);
  std::vector<float> batched(ref.n * 3);
  net->forward_batch(ref.x, batched);
  for (std::size_t i = 0; i < ref.n; ++i) {
    float y[3];
    net->forward(std::span<const float, 3072>(ref.x.data() + i * 3072, 3072), y);
    for (int k = 0; k < 3; ++k) BOOST_TEST(y[k] == batched[i * 3 + k]);
  }
}

BOOST_AUTO_TEST_SUITE_END()
