// The simulator: deterministic, kinematics checked by finite differences, labels consistent with
// the forces it applied, the thesis's hard cases present.
#define BOOST_TEST_MODULE sim
#include "cacc/sim.hpp"

#include <boost/test/unit_test.hpp>

#include <cmath>
#include <numeric>

using namespace cacc;

BOOST_AUTO_TEST_SUITE(simulator)

BOOST_AUTO_TEST_CASE(same_seed_same_log) {
  const auto a = sim::simulate({.seed = 7}), b = sim::simulate({.seed = 7}),
             c = sim::simulate({.seed = 8});
  BOOST_TEST(a.tau == b.tau);
  BOOST_TEST(a.label == b.label);
  BOOST_TEST(a.tau != c.tau);
}

BOOST_AUTO_TEST_CASE(jacobian_transpose_is_virtual_work) {
  // tau_k = F . dp/dq_k for a force F at a point p(q) of a link: finite differences of the
  // forward kinematics, independent of KDL's Jacobian.
  const sim::Arm arm;
  Rng r(3);
  for (int trial = 0; trial < 20; ++trial) {
    sim::Joints q;
    for (auto& v : q) v = r.uniform(-1.5, 1.5);
    const int link = r.integer(0, sim::dof);
    const sim::Vec3 off{r.uniform(-0.1, 0.1), r.uniform(-0.1, 0.1), r.uniform(-0.1, 0.1)};
    const sim::Vec3 f{r.normal() * 50, r.normal() * 50, r.normal() * 50};
    const auto tau = arm.torque_from_force(q, link, off, f);
    for (int k = 0; k < sim::dof; ++k) {
      auto qp = q, qm = q;
      qp[std::size_t(k)] += 1e-6, qm[std::size_t(k)] -= 1e-6;
      const auto pp = arm.point(qp, link, off), pm = arm.point(qm, link, off);
      double want = 0;
      for (int a = 0; a < 3; ++a)
        want += f[std::size_t(a)] * (pp[std::size_t(a)] - pm[std::size_t(a)]) / 2e-6;
      BOOST_TEST(std::abs(tau[std::size_t(k)] - want) < 1e-4, "link " << link << " joint " << k);
    }
  }
}

BOOST_AUTO_TEST_CASE(static_gravity_torques) {
  // Joint 1's axis is vertical, so gravity does no work on it; the shoulder carries the arm.
  const sim::Arm arm;
  const sim::Joints q{0.3, 0.8, -0.2, -1.1, 0.4, 0.9, 0.1};
  const auto g = arm.inverse_dynamics(q, {}, {});
  BOOST_TEST(std::abs(g[1]) > 1.0);
  BOOST_TEST(std::abs(g[0]) < 1e-9);
}

BOOST_AUTO_TEST_CASE(one_task_is_25_to_35_seconds_and_repeats) {
  for (std::uint64_t s = 1; s <= 6; ++s) {
    const auto log = sim::simulate({.seed = s});
    BOOST_TEST(log.samples() >= 25000u);
    BOOST_TEST(log.samples() <= 35000u);
  }
  const auto longer = sim::simulate({.seed = 2, .duration_s = 100});
  BOOST_TEST(longer.samples() >= 100000u);
  int collisions = 0;
  for (const auto& e : longer.events) collisions += e.cls == 2;
  BOOST_TEST(collisions >= 3);
}

BOOST_AUTO_TEST_CASE(labels_follow_the_forces) {
  for (std::uint64_t s = 1; s <= 10; ++s) {
    const auto log = sim::simulate({.seed = s});
    int wipes = 0;
    for (const auto& e : log.events) {
      if (e.cls == 2) {
        BOOST_TEST(e.peak_force_n >= 30.0);
        BOOST_TEST(e.peak_force_n <= 250.0);
        BOOST_TEST(e.end_ms - e.start_ms >= 10);
        BOOST_TEST(e.end_ms - e.start_ms <= 80);
        // The impact's middle is labelled Collision, and the observer sees it: the largest change
        // of tau_ext within 100 ms of onset stands out of the noise.
        const std::size_t mid = std::size_t((e.start_ms + e.end_ms) / 2);
        BOOST_TEST(log.label[mid] == 2);
        double jump = 0;
        for (std::size_t j = 0; j < log.joints(); ++j)
          for (std::size_t i = std::size_t(e.start_ms); i < std::size_t(e.start_ms) + 100; ++i)
            jump = std::max(jump, std::abs(log.at(i, j) - log.at(std::size_t(e.start_ms) - 1, j)));
        BOOST_TEST(jump > 0.3, "seed " << s << ": " << e.description);
      } else {
        if (e.description.rfind("wipe", 0) == 0) {
          ++wipes;
          BOOST_TEST(e.peak_force_n >= 10.0);
          BOOST_TEST(e.peak_force_n <= 30.0);
        }
        const std::size_t mid = std::size_t((e.start_ms + e.end_ms) / 2);
        BOOST_TEST(log.label[mid] >= 1);
      }
    }
    BOOST_TEST(wipes == 3);
  }
}

BOOST_AUTO_TEST_CASE(hard_cases_occur) {
  int soft = 0, abrupt = 0, during = 0, four = 0;
  for (std::uint64_t s = 1; s <= 40; ++s) {
    const auto log = sim::simulate({.seed = s, .four_classes = true});
    for (const auto& e : log.events) {
      soft += e.description.find("soft, slow") != std::string::npos;
      abrupt += e.description.find("strong abrupt") != std::string::npos;
      during += e.description.find("during a wipe") != std::string::npos;
    }
    four += std::count(log.label.begin(), log.label.end(), 3) > 0;
  }
  BOOST_TEST(soft > 0);
  BOOST_TEST(abrupt > 0);
  BOOST_TEST(during > 0);
  BOOST_TEST(four == during); // with four classes, every collision during a wipe is class 3
}

BOOST_AUTO_TEST_SUITE_END()
