// The simulator: deterministic, kinematics checked by finite differences, labels consistent with
// the forces it applied, the thesis's hard cases present.
#define BOOST_TEST_MODULE sim
#include "cacc/dsp/psd.hpp"
#include "cacc/dsp/thesis_image.hpp"
#include "cacc/sim.hpp"

#include <boost/test/unit_test.hpp>

#include <algorithm>
#include <array>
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
  // Both arms; a six-joint arm's seventh entry is no joint (zero torque).
  for (const auto kind : {sim::ArmKind::seven, sim::ArmKind::six}) {
    const sim::Arm arm(kind);
    Rng r(3);
    for (int trial = 0; trial < 20; ++trial) {
      sim::Joints q;
      for (auto& v : q) v = r.uniform(-1.5, 1.5);
      const int link = r.integer(0, arm.joints());
      const sim::Vec3 off{r.uniform(-0.1, 0.1), r.uniform(-0.1, 0.1), r.uniform(-0.1, 0.1)};
      const sim::Vec3 f{r.normal() * 50, r.normal() * 50, r.normal() * 50};
      const auto tau = arm.torque_from_force(q, link, off, f);
      for (int k = arm.joints(); k < sim::dof; ++k) BOOST_TEST(tau[std::size_t(k)] == 0.0);
      for (int k = 0; k < arm.joints(); ++k) {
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
}

BOOST_AUTO_TEST_CASE(static_gravity_torques) {
  // Joint 1's axis is vertical, so gravity does no work on it; the shoulder carries the arm.
  const sim::Arm arm;
  const sim::Joints q{0.3, 0.8, -0.2, -1.1, 0.4, 0.9, 0.1};
  const auto g = arm.inverse_dynamics(q, {}, {});
  BOOST_TEST(std::abs(g[1]) > 1.0);
  BOOST_TEST(std::abs(g[0]) < 1e-9);
  // The UR5e-like arm, upper arm and forearm held out horizontally (q2 = q3 = 0) and the wrist
  // at zero, where each wrist offset is vertical or along the joint axes: its shoulder carries,
  // by hand, every mass beyond it at its lever arm: the upper arm's 8.058 kg at half of 0.425 m,
  // the forearm's 2.846 kg at 0.425 + 0.3922 / 2, the wrist (1.37 + 1.3 + 0.365 kg) and the
  // 0.4 kg tool at 0.8172 m.
  const sim::Arm ur(sim::ArmKind::six);
  const sim::Joints flat{0.4, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0};
  const auto gu = ur.inverse_dynamics(flat, {}, {});
  const double want =
      9.81 * (8.058 * 0.2125 + 2.846 * (0.425 + 0.1961) + (1.37 + 1.3 + 0.365 + 0.4) * 0.8172);
  BOOST_TEST(std::abs(std::abs(gu[1]) - want) < 1e-9 * want, gu[1] << " vs " << want);
  BOOST_TEST(std::abs(gu[0]) < 1e-9);
  BOOST_TEST(gu[6] == 0.0);
}

// cacc-simulate --arm six: the same task on a six-joint arm, at a controller's 100 Hz too.
BOOST_AUTO_TEST_CASE(a_six_joint_arm_gives_six_joint_logs) {
  const auto log = sim::simulate({.seed = 3, .rate_hz = 100, .arm = sim::ArmKind::six});
  BOOST_TEST(log.joints() == 6u);
  BOOST_TEST(log.joint_ids == (std::vector<int>{1, 2, 3, 4, 5, 6}));
  BOOST_TEST(log.joint_names.front() == "ur_j1");
  BOOST_TEST(log.sample_rate_hz == 100.0);
  BOOST_TEST(log.samples() >= 2500u);
  BOOST_TEST(log.samples() <= 3500u);
  int collisions = 0, contacts = 0;
  for (const auto& e : log.events) {
    collisions += e.cls == 2, contacts += e.cls == 1;
    if (e.cls == 2) BOOST_TEST((e.link >= 1 && e.link <= 5), e.link);
  }
  BOOST_TEST(collisions == 1);
  BOOST_TEST(contacts == 4); // the wiper and three wipes
  // Every class is labelled, and during the collision some joint feels it.
  std::size_t felt = 0, labelled = 0;
  for (std::size_t i = 0; i < log.samples(); ++i)
    if (log.label[i] == 2) {
      ++labelled;
      for (std::size_t j = 0; j < 6; ++j) felt += log.joint_label[i * 6 + j] == 2;
    }
  BOOST_TEST(labelled > 0u);
  BOOST_TEST(felt > 0u);
  // It differs from the seven-joint arm's log of the same seed in more than its width.
  const auto seven = sim::simulate({.seed = 3, .rate_hz = 100});
  BOOST_TEST(seven.joints() == 7u);
  BOOST_TEST(seven.joint_names.front() == "lwr_a1");
  double diff = 0;
  for (std::size_t i = 0; i < std::min(log.samples(), seven.samples()); ++i)
    diff += std::abs(log.tau[i * 6] - seven.tau[i * 7]);
  BOOST_TEST(diff > 1.0);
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
  // The drawn forces (docs/simulator.md), scaled by the calibrated sensing model's factors.
  const auto m = sim::SensorModel::calibrated();
  for (std::uint64_t s = 1; s <= 10; ++s) {
    const auto log = sim::simulate({.seed = s});
    int wipes = 0;
    for (const auto& e : log.events) {
      if (e.cls == 2) {
        BOOST_TEST(e.peak_force_n >= 30.0 * m.collision_scale);
        BOOST_TEST(e.peak_force_n <= 250.0 * m.collision_scale);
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
          BOOST_TEST(e.peak_force_n >= 10.0 * m.contact_scale);
          BOOST_TEST(e.peak_force_n <= 30.0 * m.contact_scale);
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

namespace {

/// The thesis image's colour indices (0-255, per-image limits) of the 100-sample window of column
/// j centred on sample mid: what a thesis PNG shows of it (cacc/dsp/thesis_image.hpp).
std::array<std::uint8_t, 129> image_profile(const io::TorqueLog& log, std::size_t j,
                                            std::size_t mid) {
  static dsp::Specgram spec;
  std::vector<double> w(100), psd(129), z(129);
  for (std::size_t k = 0; k < 100; ++k) w[k] = log.at(mid - 50 + k, j);
  spec.segment_psd(w.data(), w.size(), psd.data());
  for (std::size_t k = 0; k < 129; ++k) z[k] = dsp::to_db(psd[k]);
  std::array<std::uint8_t, 129> idx{};
  dsp::thesis_image::colour_indices(z.data(), idx.data());
  return idx;
}

/// Mean |index difference| from the profile of a steady offset, whose spectrum is the window's
/// own leakage: at 0 Hz -2 dB, at 3.9 Hz the maximum, at 500 Hz -40.4 dB (numpy, 100 ones
/// zero-padded to 256, Hann, one-sided).
double distance_from_a_steady_offset(const std::array<std::uint8_t, 129>& idx) {
  static const auto steady = [] {
    io::TorqueLog flat;
    flat.tau.assign(200, 1.5), flat.time_ms.resize(200), flat.joint_ids = {1};
    return image_profile(flat, 0, 100);
  }();
  double d = 0;
  for (std::size_t k = 0; k < 129; ++k) d += std::abs(double(idx[k]) - double(steady[k]));
  return d / 129;
}

/// Median distance of the No Contact windows (every 25 ms, all joints) of seeds 1-3.
double quiet_distance(const sim::SensorModel& sensor) {
  std::vector<double> d;
  for (std::uint64_t s = 1; s <= 3; ++s) {
    const auto log = sim::simulate({.seed = s, .sensor = sensor});
    for (std::size_t mid = 100; mid + 100 < log.samples(); mid += 25)
      if (log.label[mid - 50] == 0 && log.label[mid] == 0 && log.label[mid + 49] == 0)
        for (std::size_t j = 0; j < log.joints(); ++j)
          d.push_back(distance_from_a_steady_offset(image_profile(log, j, mid)));
  }
  std::nth_element(d.begin(), d.begin() + std::ptrdiff_t(d.size() / 2), d.end());
  return d[d.size() / 2];
}

} // namespace

BOOST_AUTO_TEST_CASE(steady_offset_profile_is_the_windows_leakage) {
  // The reference itself, against numpy's values for a constant window: bin 1 (3.9 Hz) is the
  // maximum, bin 0 is 2.0 dB below it, bin 128 (the minimum) 40.36 dB below: index
  // floor(256 (40.36 - 2.0) / 40.36) = 243 at bin 0, 0 at bin 128.
  io::TorqueLog flat;
  flat.tau.assign(200, -0.7), flat.time_ms.resize(200), flat.joint_ids = {1};
  const auto idx = image_profile(flat, 0, 100);
  BOOST_TEST(int(idx[1]) == 255);
  BOOST_TEST(std::abs(int(idx[0]) - 243) <= 1);
  BOOST_TEST(int(idx[128]) == 0);
}

BOOST_AUTO_TEST_CASE(calibrated_quiet_windows_look_like_a_steady_offset) {
  // The real robot's No Contact images are a steady offset's to within about one colour index
  // (docs/simulator.md: median 0.9 on the thesis's Train images); the legacy model's white
  // noise after the observer put a flat floor under them (median about 60).
  const double calibrated = quiet_distance(sim::SensorModel::calibrated());
  const double legacy = quiet_distance(sim::SensorModel::legacy());
  BOOST_TEST(calibrated < 2.0);
  BOOST_TEST(legacy > 20.0);
}

BOOST_AUTO_TEST_CASE(calibrated_collisions_carry_more_20_to_80_hz_than_contacts) {
  // The guarantee the realism work keeps: a collision's window shows more of bins 5-20
  // (20-78 Hz) than a wipe's, on the joints the collision loads.
  double coll = 0, cont = 0;
  int nc = 0, nw = 0;
  for (std::uint64_t s = 1; s <= 6; ++s) {
    const auto log = sim::simulate({.seed = s});
    for (const auto& e : log.events) {
      const std::size_t mid = std::size_t((e.start_ms + e.end_ms) / 2);
      const std::size_t joints = e.cls == 2 ? std::size_t(e.link) + 1 : log.joints();
      for (std::size_t j = 0; j < joints; ++j) {
        const auto idx = image_profile(log, j, mid);
        double band = 0;
        for (std::size_t k = 5; k <= 20; ++k) band += idx[k];
        (e.cls == 2 ? coll : cont) += band / 16, ++(e.cls == 2 ? nc : nw);
      }
    }
  }
  BOOST_TEST_REQUIRE(nc > 0);
  BOOST_TEST_REQUIRE(nw > 0);
  BOOST_TEST(coll / nc > cont / nw + 10, "collision " << coll / nc << ", contact " << cont / nw);
}

BOOST_AUTO_TEST_CASE(joint_labels_follow_the_loads) {
  // A joint's label is the arm's where it feels the events and 0 elsewhere; a force on link k
  // loads joints 0..k alone (J^T F), so no joint past a collision's link is labelled Collision.
  int events = 0, felt = 0;
  for (std::uint64_t s = 1; s <= 4; ++s) {
    const auto log = sim::simulate({.seed = s});
    BOOST_TEST_REQUIRE(log.joint_label.size() == log.tau.size());
    for (std::size_t i = 0; i < log.samples(); ++i)
      for (std::size_t j = 0; j < log.joints(); ++j) {
        const int y = log.joint_label[i * log.joints() + j];
        // (a joint may feel a wipe's contact and not the collision that happens during it)
        const bool ok = y == 0 || y == log.label[i] || (log.label[i] == 2 && y == 1);
        BOOST_TEST_REQUIRE(ok, "sample " << i << " joint " << j << ": " << y);
      }
    for (const auto& e : log.events) {
      ++events;
      const std::size_t mid = std::size_t((e.start_ms + e.end_ms) / 2);
      bool any = false;
      for (std::size_t j = 0; j < log.joints(); ++j) {
        const int y = log.joint_label[mid * log.joints() + j];
        any = any || y == e.cls;
        if (e.cls == 2 && int(j) > e.link)
          BOOST_TEST(y == 0, "joint " << j << " past link " << e.link);
      }
      felt += any;
    }
  }
  BOOST_TEST(felt >= events * 3 / 4, felt << " of " << events << " events felt by a joint");
  // The threshold's two ends: 0 Nm, every joint up to a collision's link feels it; a huge one,
  // none does.
  const auto all = sim::simulate({.seed = 2, .feel_nm = 0}),
             none = sim::simulate({.seed = 2, .feel_nm = 1e9});
  for (const auto& e : all.events)
    if (e.cls == 2) {
      const std::size_t mid = std::size_t((e.start_ms + e.end_ms) / 2);
      for (std::size_t j = 0; j <= std::size_t(e.link); ++j)
        BOOST_TEST(all.joint_label[mid * all.joints() + j] == 2);
    }
  BOOST_TEST(std::count(none.joint_label.begin(), none.joint_label.end(), 0) ==
             std::ptrdiff_t(none.joint_label.size()));
  BOOST_TEST(none.label == all.label); // the arm's label does not depend on it
}

BOOST_AUTO_TEST_CASE(coloured_fluctuations_keep_their_variance_and_cutoff) {
  // A first-order low-passed unit noise: variance 1, lag-1 correlation exp(-2 pi f dt); 0 Hz
  // passes the draw through (white, as before the bandwidth existed).
  Rng r(3);
  double v = 0, w = 0, prev = 0, sum2 = 0, lag = 0;
  const int n = 200000;
  for (int i = 0; i < n; ++i) {
    const double draw = r.normal();
    BOOST_TEST(sim::detail::coloured(draw, w, 0, 1e-3) == draw);
    const double x = sim::detail::coloured(draw, v, 50, 1e-3);
    sum2 += x * x, lag += x * prev, prev = x;
  }
  BOOST_TEST(sum2 / n == 1.0, boost::test_tools::tolerance(0.03));
  BOOST_TEST(lag / sum2 == std::exp(-2 * std::numbers::pi * 50 * 1e-3),
             boost::test_tools::tolerance(0.01));
}

BOOST_AUTO_TEST_CASE(impact_duration_and_exponent_shape_the_collision) {
  // Undamped, the impact peaks at half its duration, so at a sixth it is sin(pi/6)^e = 0.5^e.
  BOOST_TEST(sim::detail::impact_shape(0.01, 0.02, 0) == 1.0, boost::test_tools::tolerance(1e-12));
  for (double e : {0.7, 1.5})
    BOOST_TEST(sim::detail::impact_shape(0.02 / 6, 0.02, 0, e) == std::pow(0.5, e),
               boost::test_tools::tolerance(1e-12));
  // The duration scale shortens every collision from the same onset; the task is the same.
  sim::SimOptions half{.seed = 5};
  half.sensor.impact_duration_scale = 0.5;
  const auto a = sim::simulate({.seed = 5}), b = sim::simulate(half);
  int collisions = 0;
  BOOST_TEST_REQUIRE(a.events.size() == b.events.size());
  for (std::size_t i = 0; i < a.events.size(); ++i) {
    BOOST_TEST(a.events[i].start_ms == b.events[i].start_ms);
    if (a.events[i].cls != 2) continue;
    ++collisions;
    const double da = double(a.events[i].end_ms - a.events[i].start_ms),
                 db = double(b.events[i].end_ms - b.events[i].start_ms);
    BOOST_TEST(std::abs(db - 0.5 * da) <= 1.0, da << " ms -> " << db << " ms");
  }
  BOOST_TEST(collisions >= 1);
}

BOOST_AUTO_TEST_CASE(wipe_noise_acts_only_from_the_first_wipe) {
  // Off by default; on, the log is the same up to the first wipe and differs while it acts.
  sim::SimOptions noisy{.seed = 5};
  noisy.sensor.wipe_noise = 0.0125;
  const auto a = sim::simulate({.seed = 5}), b = sim::simulate(noisy);
  std::int64_t first = -1;
  for (const auto& e : a.events)
    if (e.description.starts_with("wipe")) {
      first = e.start_ms;
      break;
    }
  BOOST_TEST_REQUIRE(first > 0);
  const auto upto = std::size_t(first) * std::size_t(sim::dof);
  BOOST_TEST(std::equal(a.tau.begin(), a.tau.begin() + std::ptrdiff_t(upto), b.tau.begin()));
  BOOST_TEST(!std::equal(a.tau.begin() + std::ptrdiff_t(upto),
                         a.tau.begin() + std::ptrdiff_t(upto + 200 * sim::dof),
                         b.tau.begin() + std::ptrdiff_t(upto)));
  BOOST_TEST(a.label == b.label);
}

BOOST_AUTO_TEST_CASE(legacy_and_calibrated_share_the_task) {
  // The sensing model changes what the observer reports, not what happens: same events.
  const auto a = sim::simulate({.seed = 5}),
             b = sim::simulate({.seed = 5, .sensor = sim::SensorModel::legacy()});
  BOOST_TEST_REQUIRE(a.events.size() == b.events.size());
  for (std::size_t i = 0; i < a.events.size(); ++i) {
    BOOST_TEST(a.events[i].start_ms == b.events[i].start_ms);
    BOOST_TEST(a.events[i].end_ms == b.events[i].end_ms);
    BOOST_TEST(a.events[i].link == b.events[i].link);
  }
  BOOST_TEST(a.tau != b.tau);
}

BOOST_AUTO_TEST_SUITE_END()
