// Detection metrics (cacc/eval) on hand-made label and state traces with answers worked out by
// hand from the rules in detection.hpp; the plots' tick positions against matplotlib's; the
// sweep and confusion pictures' marks at the pixels worked out by hand.
#define BOOST_TEST_MODULE eval
#include "cacc/eval/detection.hpp"
#include "cacc/plot/axis.hpp"
#include "cacc/plot/confusion.hpp"
#include "cacc/plot/sweep.hpp"
#include "cacc/plot/trials.hpp"

#include "common/files.hpp"

#include <boost/test/unit_test.hpp>

#include <cmath>
#include <cstdint>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

using namespace cacc;

namespace {

struct Trace {
  std::vector<std::int64_t> time_ms;
  std::vector<std::uint8_t> label, state;
  explicit Trace(std::size_t n) : label(n, 0), state(n, 0) {
    for (std::size_t i = 0; i < n; ++i) time_ms.push_back(5000 + std::int64_t(i));
  }
  void set(std::vector<std::uint8_t>& v, std::size_t from, std::size_t to, std::uint8_t x) {
    for (std::size_t i = from; i < to; ++i) v[i] = x;
  }
};

} // namespace

BOOST_AUTO_TEST_SUITE(detection)

BOOST_AUTO_TEST_CASE(label_bits) {
  BOOST_TEST(!eval::is_collision(0));
  BOOST_TEST(!eval::is_collision(1));
  BOOST_TEST(eval::is_collision(2));
  BOOST_TEST(eval::is_collision(3)); // Contact+Collision
  BOOST_TEST(eval::is_contact(1));
  BOOST_TEST(eval::is_contact(3));
  BOOST_TEST(!eval::is_contact(2));
}

BOOST_AUTO_TEST_CASE(episodes_are_the_runs_of_collision_labels) {
  const std::vector<std::uint8_t> label = {0, 0, 2, 2, 0, 3, 3, 2, 1, 2};
  const auto e = eval::collision_episodes(label);
  BOOST_TEST_REQUIRE(e.size() == 3u);
  BOOST_TEST(e[0].begin == 2u);
  BOOST_TEST(e[0].end == 4u);
  BOOST_TEST(e[1].begin == 5u); // 3 and 2 are one collision
  BOOST_TEST(e[1].end == 8u);
  BOOST_TEST(e[2].begin == 9u);
  BOOST_TEST(e[2].end == 10u);
  BOOST_TEST(eval::collision_episodes(std::vector<std::uint8_t>{0, 1, 1}).empty());
}

// Three collisions: A [100, 130) found 12 ms after its onset; B [500, 520) only answered at 730,
// past its end + 200 ticks, so missed, and that state is an alarm; C [800, 810) with a state that
// rose at 795, before it: found with delay 0, and the rise is an alarm. One more alarm at 400 (A
// explains states up to 130 + 200).
BOOST_AUTO_TEST_CASE(delay_recall_and_alarms_by_hand) {
  Trace t(1000);
  t.set(t.label, 100, 130, 2);
  t.set(t.label, 500, 520, 2);
  t.set(t.label, 800, 810, 3);
  t.set(t.state, 112, 160, 2);
  t.set(t.state, 400, 405, 2);
  t.set(t.state, 730, 740, 2);
  t.set(t.state, 795, 805, 2);
  const auto d = eval::detect(t.time_ms, t.label, t.state);
  BOOST_TEST(d.collisions == 3u);
  BOOST_TEST(d.found() == 2u);
  BOOST_TEST_REQUIRE(d.delays.size() == 2u);
  BOOST_TEST(d.delays[0] == 12.0f);
  BOOST_TEST(d.delays[1] == 0.0f);
  BOOST_TEST(d.alarms == 3u);
  BOOST_TEST(std::abs(d.recall() - 2.0 / 3.0) < 1e-12);
  BOOST_TEST(std::abs(d.minutes - 1000.0 / 60000.0) < 1e-12);
  BOOST_TEST(std::abs(d.false_alarms_per_min() - 180.0) < 1e-9);
  BOOST_TEST(d.delay_median() == 12.0); // nearest rank below: index 1 of {0, 12}
  BOOST_TEST(d.delay_p95() == 12.0);
  // The same, event by event: where each collision was found, where each alarm began.
  const auto ev = eval::detection_events(t.label, t.state);
  BOOST_TEST_REQUIRE(ev.collisions.size() == 3u);
  BOOST_TEST(ev.collisions[1].begin == 500u);
  BOOST_TEST(ev.collisions[1].end == 520u);
  BOOST_TEST(ev.detected_at == (std::vector<std::ptrdiff_t>{112, -1, 800}),
             boost::test_tools::per_element());
  BOOST_TEST(ev.alarms == (std::vector<std::size_t>{400, 730, 795}),
             boost::test_tools::per_element());
  // Scoring the events themselves gives the same figures (cacc-predict prints both).
  const auto from_events = eval::detect(t.time_ms, ev);
  BOOST_TEST(from_events.delays == d.delays, boost::test_tools::per_element());
  BOOST_TEST(from_events.alarms == d.alarms);
  BOOST_TEST(from_events.collisions == d.collisions);
  BOOST_TEST(from_events.minutes == d.minutes);
  const std::vector<std::int64_t> shorter(t.time_ms.begin(), t.time_ms.begin() + 600);
  BOOST_CHECK_THROW((void)eval::detect(shorter, ev), std::invalid_argument); // C ends at 810

  // Held states: with a hold of 15 ticks, B's tail reaches 735, so the rise at 730 is explained.
  const auto held = eval::detect(t.time_ms, t.label, t.state, {200, 15});
  BOOST_TEST(held.alarms == 2u);
  BOOST_TEST(held.found() == 2u);
  // A shorter explanation window: A is still found (12 < 30 + 5), B's answer is further out.
  const auto tight = eval::detect(t.time_ms, t.label, t.state, {5, 0});
  BOOST_TEST(tight.found() == 2u);
  BOOST_TEST(tight.alarms == 3u);
}

BOOST_AUTO_TEST_CASE(a_state_that_never_comes_and_one_that_never_goes) {
  Trace t(600);
  t.set(t.label, 200, 250, 2);
  const auto none = eval::detect(t.time_ms, t.label, t.state);
  BOOST_TEST(none.collisions == 1u);
  BOOST_TEST(none.found() == 0u);
  BOOST_TEST(none.recall() == 0.0);
  BOOST_TEST(none.alarms == 0u);
  BOOST_TEST(std::isnan(none.delay_median()));
  t.set(t.state, 0, 600, 2); // in Collision from the first tick: one alarm, delay 0
  const auto all = eval::detect(t.time_ms, t.label, t.state);
  BOOST_TEST(all.found() == 1u);
  BOOST_TEST(all.delays[0] == 0.0f);
  BOOST_TEST(all.alarms == 1u);
}

BOOST_AUTO_TEST_CASE(no_collision_to_find_and_gaps_in_time) {
  Trace t(100);
  t.time_ms[50] = 7000; // time, not ticks, gives the minutes and the delays
  for (std::size_t i = 51; i < 100; ++i) t.time_ms[i] = 7000 + std::int64_t(i - 50);
  const auto d = eval::detect(t.time_ms, t.label, t.state);
  BOOST_TEST(d.collisions == 0u);
  BOOST_TEST(d.recall() == 1.0);
  BOOST_TEST(std::abs(d.minutes - 2050.0 / 60000.0) < 1e-12);
  std::vector<std::uint8_t> short_state(99, 0);
  BOOST_CHECK_THROW(eval::detect(t.time_ms, t.label, short_state), std::invalid_argument);
  const auto empty = eval::detect({}, {}, {});
  BOOST_TEST(empty.minutes == 0.0);
  BOOST_TEST(empty.false_alarms_per_min() == 0.0);
}

BOOST_AUTO_TEST_CASE(flickering_labels_merge_into_one_collision) {
  // 10 ms ticks: collisions at 10-20, 40, 80 ms; the first two 20 ms apart, the next 40.
  const std::vector<std::uint8_t> label = {0, 2, 2, 1, 2, 0, 0, 0, 2, 1, 0};
  std::vector<std::int64_t> t;
  for (std::int64_t i = 0; i < 11; ++i) t.push_back(10 * i);
  BOOST_TEST(eval::collision_episodes(label).size() == 3u);
  const auto merged = eval::merge_collision_gaps(label, t, 20);
  BOOST_TEST(merged == (std::vector<std::uint8_t>{0, 2, 2, 3, 2, 0, 0, 0, 2, 1, 0}),
             boost::test_tools::per_element()); // the Contact in the gap kept
  BOOST_TEST(eval::collision_episodes(merged).size() == 2u);
  BOOST_TEST(eval::merge_collision_gaps(label, t, 40) ==
                 (std::vector<std::uint8_t>{0, 2, 2, 3, 2, 2, 2, 2, 2, 1, 0}),
             boost::test_tools::per_element());
  BOOST_TEST(eval::merge_collision_gaps(label, t, 0) == label, boost::test_tools::per_element());
  BOOST_TEST(eval::merge_collision_gaps(label, t, 19) == label, boost::test_tools::per_element());
}

BOOST_AUTO_TEST_CASE(windowed_decisions_by_hand) {
  // 100 Hz: samples every 10 ms from 0. Collisions at samples [20, 22) (200-210 ms, 20 ms long)
  // and [60, 70) (600-690 ms). A window's decision point is 50 ms before its end (tail 50);
  // decisions every 30 ms from 30 ms to 900 ms.
  std::vector<std::int64_t> time_ms;
  for (int i = 0; i < 100; ++i) time_ms.push_back(10 * i);
  const std::vector<eval::Episode> episodes{{20, 22}, {60, 70}};
  std::vector<std::int64_t> asked;
  // Collision called at 240 ms (inside the first's reach: 200 <= 240 < 220 + 50) and at 750 ms
  // (past the second's: 700 + 50 = 750 is the first point that no longer overlaps it).
  const auto calls = [&](std::int64_t ms) {
    asked.push_back(ms);
    return ms == 240 || ms == 750;
  };
  const auto hits = eval::window_detections(episodes, time_ms, 10, 50, {30, 900, 30}, calls);
  BOOST_TEST_REQUIRE(hits.size() == 2u);
  BOOST_TEST(hits[0].onset_ms == 200);
  BOOST_TEST(hits[0].duration_ms == 20); // two samples of 10 ms
  BOOST_TEST(hits[0].window_ms.value() == 240);
  BOOST_TEST(hits[0].delay_ms() == 240 + 50 - 200);
  BOOST_TEST(hits[1].onset_ms == 600);
  BOOST_TEST(hits[1].duration_ms == 100);
  BOOST_TEST(!hits[1].window_ms.has_value());
  // Asked on the grid from the first point at or after each onset, until found or out of reach.
  const std::vector<std::int64_t> want{210, 240, 600, 630, 660, 690, 720};
  BOOST_TEST(asked == want, boost::test_tools::per_element());
  // The grid ends the search: decisions only up to 220 ms miss the first.
  BOOST_TEST(!eval::window_detections(episodes, time_ms, 10, 50, {30, 220, 30}, calls)[0]
                  .window_ms.has_value());
  BOOST_CHECK_THROW(eval::window_detections(std::vector<eval::Episode>{{90, 101}}, time_ms, 10, 50,
                                            {0, 900, 10}, calls),
                    std::invalid_argument);
  // Windowed false alarms: Collision calls among the windows that are not Collision.
  const std::vector<std::uint8_t> truth{0, 0, 1, 2, 2, 0}, called{2, 0, 2, 2, 0, 0};
  BOOST_TEST(eval::quiet_window_alarm_rate(truth, called) == 2.0 / 4.0);
  BOOST_TEST(eval::quiet_window_alarm_rate(std::vector<std::uint8_t>{2},
                                           std::vector<std::uint8_t>{2}) == 0.0);
}

BOOST_AUTO_TEST_SUITE_END()

// Ticks at the positions matplotlib's MaxNLocator puts them (tests/reference/nice_ticks.csv,
// written by make_tick_fixtures.py), and labels with the decimals their step needs.
BOOST_AUTO_TEST_SUITE(plot_axes)

BOOST_AUTO_TEST_CASE(ticks_sit_where_matplotlib_puts_them) {
  std::ifstream in(test::fixture("nice_ticks.csv"));
  BOOST_TEST_REQUIRE(in.good());
  int cases = 0;
  for (std::string line; std::getline(in, line);) {
    if (line.empty() || line[0] == '#') continue;
    std::vector<std::string> f;
    std::stringstream ss(line);
    for (std::string x; std::getline(ss, x, ';');) f.push_back(x);
    BOOST_TEST_REQUIRE(f.size() == 5u, line);
    std::vector<double> want;
    std::stringstream ts(f[4]);
    for (double v; ts >> v;) want.push_back(v);
    const double lo = std::stod(f[0]), hi = std::stod(f[1]);
    const auto got = plot::nice_ticks(lo, hi, std::stoi(f[2]), f[3] == "1");
    BOOST_TEST_REQUIRE(got.size() == want.size(), line);
    for (std::size_t i = 0; i < got.size(); ++i)
      BOOST_TEST(std::abs(got[i] - want[i]) <= 1e-9 * std::abs(hi - lo), line);
    ++cases;
  }
  BOOST_TEST(cases >= 20);
  BOOST_TEST(plot::nice_ticks(3, 3).size() == 1u); // an empty range: its one value
  BOOST_TEST(plot::nice_ticks(0, NAN).empty());
}

BOOST_AUTO_TEST_CASE(labels_carry_the_decimals_of_the_step) {
  BOOST_TEST(plot::tick_label(0.6000000000000001, 0.2) == "0.6");
  BOOST_TEST(plot::tick_label(0.25, 0.25) == "0.25");
  BOOST_TEST(plot::tick_label(1000.2, 0.2) == "1000.2");
  BOOST_TEST(plot::tick_label(-1e-17, 0.5) == "0.0");
  BOOST_TEST(plot::tick_label(20, 20) == "20");
  BOOST_TEST(plot::tick_label(2.5e-6, 5e-7) == "2.5e-06");
}

BOOST_AUTO_TEST_SUITE_END()

BOOST_AUTO_TEST_SUITE(pictures)

BOOST_AUTO_TEST_CASE(a_confusion_matrix_shades_each_cell_by_its_row_share) {
  // Rows: class 0 half right, half as 1; class 1 all right; class 2 all as 0.
  const std::vector<std::uint8_t> truth{0, 0, 1, 1, 1, 2}, pred{0, 1, 1, 1, 1, 0};
  const train::Confusion cm(3, truth.data(), pred.data(), truth.size());
  const cv::Mat img = plot::plot_confusion(cm, {"No Contact", "Contact", "Collision"});
  BOOST_TEST(img.rows == 90 + 3 * 110 + 60);
  BOOST_TEST(img.cols == 200 + 3 * 110 + 40);
  // A cell's top-left corner (no text there): 255 - 200 x share in blue and green, red full.
  auto corner = [&](int t, int p) {
    return img.at<cv::Vec3b>(90 + t * 110 + 3, 200 + p * 110 + 3);
  };
  const double share[3][3] = {{0.5, 0.5, 0}, {0, 1, 0}, {1, 0, 0}};
  for (int t = 0; t < 3; ++t)
    for (int p = 0; p < 3; ++p) {
      const int v = share[t][p] == 1 ? 55 : share[t][p] == 0.5 ? 155 : 255;
      BOOST_TEST((corner(t, p) == cv::Vec3b(std::uint8_t(v), std::uint8_t(v), 255)),
                 "cell " << t << "," << p << ": " << corner(t, p));
    }
  BOOST_CHECK_THROW(plot::plot_confusion(cm, {"a", "b"}), Error);
}

BOOST_AUTO_TEST_CASE(a_sweep_circles_the_chosen_point_and_marks_the_budget) {
  // Row 0: recall 1/2 at 1 alarm in 4 minutes (0.25 a minute), confirm 1; row 1: recall 1 at 4 a
  // minute, confirm 2. The false-alarm axis ends at 4 (more than twice the budget 0.5), on a
  // square-root scale over 640 pixels from x = 80; recall over 420 pixels up from y = 470.
  std::vector<rt::SweepRow> rows(2);
  rows[0].point.confirm_collision = 1, rows[1].point.confirm_collision = 2;
  rows[0].detection.collisions = 2, rows[0].detection.delays = {10};
  rows[0].detection.alarms = 1, rows[0].detection.minutes = 4;
  rows[1].detection.collisions = 1, rows[1].detection.delays = {5};
  rows[1].detection.alarms = 4, rows[1].detection.minutes = 1;
  const cv::Mat img = plot::plot_sweep(rows, 0.5, 0, "sweep");
  const auto dark = [&](int x, int y) {
    const auto c = img.at<cv::Vec3b>(y, x);
    return c[0] < 100 && c[1] < 100 && c[2] < 100;
  };
  // Row 0 at x = 80 + sqrt(0.25 / 4) 640 = 240, y = 470 - 0.5 x 420 = 260: a circle of radius 7.
  BOOST_TEST(dark(247, 260));
  BOOST_TEST(dark(233, 260));
  BOOST_TEST(dark(240, 253));
  // Row 1 (not chosen) at x = 720, y = 50: no circle 7 pixels left of it.
  BOOST_TEST(!dark(713, 60));
  // The budget, 0.5 a minute, at x = 80 + sqrt(0.5 / 4) 640 = 306: a red line.
  const auto red = img.at<cv::Vec3b>(400, 306);
  BOOST_TEST((red[2] > 150 && red[0] < 100 && red[1] < 100), "budget line " << red);
  BOOST_TEST(plot::sweep_frame(rows, 0.5).at(0.25, 0.5) == cv::Point(240, 260));
}

BOOST_AUTO_TEST_CASE(trials_are_dots_and_the_best_so_far_a_step_line) {
  // Trials 1 (0.5) and 2 (0.7), higher is better: the value axis is 0.49..0.71 (5 % padding)
  // over 340 pixels up from y = 390, trials over 780 pixels from x = 80 (the last trial at the
  // right end). Trial 1 at x = 470, y = 390 - int(0.01 / 0.22 x 340) = 375; trial 2 at x = 860,
  // y = 390 - int(0.21 / 0.22 x 340) = 66. The best-so-far line runs from trial 1 along y = 375
  // to x = 860 and up to trial 2, over the dots.
  const cv::Mat img = plot::plot_trials({{1, 0.5}, {2, 0.7}}, false, "t");
  const auto is = [&](int x, int y, cv::Vec3b c) { return img.at<cv::Vec3b>(y, x) == c; };
  const cv::Vec3b dot(220, 120, 30), line(30, 80, 200), white(255, 255, 255);
  BOOST_TEST(is(470, 378, dot));   // below the line, inside trial 1's dot
  BOOST_TEST(is(665, 375, line));  // the step from trial 1 to trial 2
  BOOST_TEST(is(860, 200, line));  // and up to trial 2
  BOOST_TEST(is(480, 300, white)); // (x = 470 is trial 1's grid line)
  // A loss: lower is better, so the line stays at the first trial's level when the second is worse.
  const cv::Mat loss = plot::plot_trials({{1, 0.5}, {2, 0.7}}, true, "t");
  BOOST_TEST(loss.at<cv::Vec3b>(375, 665) == line);
  BOOST_TEST(loss.at<cv::Vec3b>(200, 850) == white);
  BOOST_TEST(loss.at<cv::Vec3b>(200, 860) != line); // no step up to trial 2
}

BOOST_AUTO_TEST_SUITE_END()
