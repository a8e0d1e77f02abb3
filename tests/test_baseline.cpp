// The baselines: the thesis's pixel thresholds (checked against the thesis's own numbers in
// test_cli) and the observer-residual thresholds, on logs whose answers are known by construction.
#define BOOST_TEST_MODULE baseline
#include "cacc/baseline/observer_threshold.hpp"
#include "cacc/baseline/pixel_threshold.hpp"
#include "cacc/core/random.hpp"
#include "cacc/core/torque_log.hpp"

#include <boost/test/unit_test.hpp>

using namespace cacc;

namespace {

/// One joint, 12 s at 1 kHz: noise of 0.05 Nm; a model error of `motion_error` |qd| while the arm
/// moves (qd = 1 rad/s over [1, 3) s and [7, 9) s); a contact of `contact_nm` over [4, 5) s
/// (arm still); a collision, a 40 ms half-sine of 20 Nm at `collision_s`.
TorqueLog make_log(std::uint64_t seed, double contact_nm, double motion_error, double collision_s) {
  Rng r(seed);
  TorqueLog l;
  l.joint_ids = {1};
  l.joint_names = {"j1"};
  const std::size_t n = 12000;
  for (std::size_t i = 0; i < n; ++i) {
    const double t = double(i) / 1000;
    const bool moving = (t >= 1 && t < 3) || (t >= 7 && t < 9);
    const double qd = moving ? 1.0 : 0.0;
    double tau = 0.05 * r.normal() + motion_error * qd;
    std::uint8_t y = 0;
    if (t >= 4 && t < 5) tau += contact_nm, y = 1;
    if (t >= collision_s && t < collision_s + 0.04) {
      tau += 20 * std::sin(3.14159265 * (t - collision_s) / 0.04), y = 2;
    }
    l.tau.push_back(tau);
    l.qd.push_back(qd);
    l.q.push_back(0);
    l.time_ms.push_back(std::int64_t(i));
    l.label.push_back(y);
  }
  return l;
}

double window_accuracy(const baseline::ObserverThreshold& m, const TorqueLog& l,
                       int& missed_contact) {
  std::size_t ok = 0, n = 0;
  missed_contact = 0;
  for (std::int64_t ms = 50; ms < 11950; ms += 5) {
    const int y = l.label[std::size_t(ms)], p = m.classify(l, 0, ms);
    ok += p == y, ++n;
    missed_contact += y == 1 && p == 0;
  }
  return double(ok) / double(n);
}

} // namespace

BOOST_AUTO_TEST_SUITE(pixel_thresholds)

BOOST_AUTO_TEST_CASE(the_thesis_ranges_in_its_order) {
  using baseline::classify_threshold;
  // Pixel 3: No Contact in [132, 149], Contact <= 131, Collision >= 150, between: Unknown.
  BOOST_TEST(classify_threshold(2, 140) == 0);
  BOOST_TEST(classify_threshold(2, 131) == 1);
  BOOST_TEST(classify_threshold(2, 150) == 2);
  BOOST_TEST(classify_threshold(2, 131.5) == baseline::unknown_class);
  // Pixel 1: Contact for >= 81 or <= 39, Collision in [40, 43] or [57, 80].
  BOOST_TEST(classify_threshold(0, 39) == 1);
  BOOST_TEST(classify_threshold(0, 42) == 2);
  BOOST_TEST(classify_threshold(0, 56.5) == baseline::unknown_class);
  BOOST_TEST(classify_threshold(1, 103) == 2);
  BOOST_TEST(classify_threshold(1, 90) == 1);
  BOOST_TEST(std::abs(baseline::grayscale(68, 1, 84) - (0.299 * 68 + 0.587 + 0.114 * 84)) < 1e-12);
}

BOOST_AUTO_TEST_SUITE_END()

BOOST_AUTO_TEST_SUITE(observer_thresholds)

BOOST_AUTO_TEST_CASE(finds_contacts_and_collisions_on_a_log_it_was_not_fitted_on) {
  const auto m = baseline::ObserverThreshold::fit({make_log(1, 2.0, 0.0, 10.0)}, false);
  // The threshold sits just above the noise (0.05 Nm: the peak of 100 samples is about 3 sigma).
  BOOST_TEST(m.joints[0].c > 0.12);
  BOOST_TEST(m.joints[0].c < 0.3);
  const auto test = make_log(2, 2.0, 0.0, 6.0);
  int missed = 0;
  BOOST_TEST(window_accuracy(m, test, missed) > 0.97);
  BOOST_TEST(missed == 0);
  // The collision at 6 s: the window centred on its onset already holds the impact.
  BOOST_TEST(m.classify(test, 0, 6000) == 2);
  BOOST_TEST(m.classify(test, 0, 5800) == 0);
  BOOST_TEST(m.classify(test, 0, 4500) == 1);
}

BOOST_AUTO_TEST_CASE(a_time_varying_threshold_keeps_small_contacts_that_motion_would_hide) {
  // Moving costs 1.5 Nm of model error; the contact (arm still) is 0.8 Nm. A constant threshold
  // must sit above the motion error and misses the contact; the time-varying one does not.
  const auto train = make_log(3, 0.8, 1.5, 10.0);
  const auto constant = baseline::ObserverThreshold::fit({train}, false);
  const auto varying = baseline::ObserverThreshold::fit({train}, true);
  BOOST_TEST(constant.joints[0].c > 1.5);
  BOOST_TEST(varying.joints[0].a > 1.2); // the slope of the error on |qd|
  const auto test = make_log(4, 0.8, 1.5, 6.0);
  int missed_constant = 0, missed_varying = 0;
  const double acc_c = window_accuracy(constant, test, missed_constant);
  const double acc_v = window_accuracy(varying, test, missed_varying);
  BOOST_TEST(missed_constant > 150); // nearly all 200 contact windows
  BOOST_TEST(missed_varying == 0);
  BOOST_TEST(acc_v > acc_c + 0.06); // the contact's windows are 8.4 % of all
}

BOOST_AUTO_TEST_CASE(refuses_logs_it_cannot_fit) {
  auto l = make_log(5, 1.0, 0.0, 6.0);
  l.qd.clear();
  BOOST_CHECK_THROW(baseline::ObserverThreshold::fit({l}, true), Error);
  l.label.clear();
  BOOST_CHECK_THROW(baseline::ObserverThreshold::fit({l}, false), Error);
  BOOST_CHECK_THROW(baseline::ObserverThreshold::fit({}, false), Error);
}

BOOST_AUTO_TEST_SUITE_END()
