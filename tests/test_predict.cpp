// Predicting, as functions (cacc/eval/predictions.hpp, cacc/data/predict.hpp, the loop's window
// accuracy and slices): what cacc-predict and cacc-replay report, checked on hand-made logs and a
// scripted network against values worked out by hand.
#include "cacc/core/sequential.hpp"
#include "cacc/data/predict.hpp"
#include "cacc/eval/predictions.hpp"
#include "cacc/layers/layers.hpp"
#include "cacc/realtime/replay.hpp"
#include "common/files.hpp"
#include "error_of.hpp"

#include <boost/test/unit_test.hpp>

#include <filesystem>
#include <fstream>

using namespace cacc;
namespace fs = std::filesystem;

namespace {

/// A network that answers its k-th sample with script[k mod size] and counts its samples.
class Scripted final : public AnyNetwork {
public:
  Scripted(DynShape in, std::vector<std::vector<float>> script)
      : topo_(Sequential<Input<1, 1, 1>, Flatten, Dense<3>, Softmax>::topology()),
        script_(std::move(script)) {
    topo_.input = in;
  }
  const Topology& topology() const noexcept override { return topo_; }
  std::size_t forward_batch(std::span<const float> x, std::span<float> y) noexcept override {
    const std::size_t n = x.size() / topo_.input.size();
    for (std::size_t i = 0; i < n; ++i, ++calls) {
      const auto& p = script_[calls % script_.size()];
      std::copy(p.begin(), p.end(), y.begin() + std::ptrdiff_t(3 * i));
    }
    return n;
  }
  int threads() const noexcept override { return 1; }
  std::size_t calls = 0;

private:
  Topology topo_;
  std::vector<std::vector<float>> script_;
};

/// `n` samples of 2 joints (ids 3 and 5) every `period` ms from 0, torque i on joint 3; labels
/// Collision on samples [c0, c1).
TorqueLog ramp(std::size_t n, int period, std::size_t c0, std::size_t c1) {
  TorqueLog log;
  log.sample_rate_hz = 1000.0 / period;
  log.joint_ids = {3, 5}, log.joint_names = {"a", "b"};
  for (std::size_t i = 0; i < n; ++i) {
    log.time_ms.push_back(std::int64_t(i) * period);
    log.tau.push_back(double(i)), log.tau.push_back(0.5);
    log.label.push_back(i >= c0 && i < c1 ? 2 : 0);
  }
  return log;
}

} // namespace

BOOST_AUTO_TEST_SUITE(predictions)

BOOST_AUTO_TEST_CASE(counts_latency_and_arm_states_by_hand) {
  std::vector<eval::Prediction> rows = {
      {"a", {0.7f, 0.2f, 0.1f}, 0},
      {"b", {0.1f, 0.2f, 0.7f}, 1},
      {"c", {0.1f, 0.6f, 0.3f}, -1},
      {"d", {0.2f, 0.1f, 0.7f}, 2, -1, -1, 1}}; // d: called Contact, not the argmax
  BOOST_TEST(rows[3].predicted() == 1);
  const eval::PredictionCounts c(rows, 3);
  BOOST_TEST(c.predictions == 4u);
  BOOST_TEST(c.known == 3u);
  BOOST_TEST(c.right == 1u); // a only
  BOOST_TEST((c.count == std::vector<std::size_t>{1, 2, 1}));
  BOOST_TEST(c.accuracy() == 1.0 / 3);
  const std::vector<double> us = {900, 30, 10, 20};
  const auto f = eval::timing_figures(us);
  BOOST_TEST(f.first == 0.9);
  BOOST_TEST(f.following_median == 0.02);
  BOOST_TEST(f.following_max == 0.03);
  BOOST_TEST(std::isnan(eval::timing_figures(std::vector<double>{5}).following_median));
  const std::vector<std::uint8_t> state = {0, 0, 2, 2, 1}, label = {0, 2, 3, 2, 0};
  const auto s = eval::state_counts(state, label);
  BOOST_TEST(s.count[0] == 2u);
  BOOST_TEST(s.count[1] == 1u);
  BOOST_TEST(s.count[2] == 2u);
  BOOST_TEST(s.right == 3u); // ticks 0, 2 (label 3 counts as Collision), 3
  BOOST_TEST(s.accuracy() == 0.6);
  BOOST_TEST(std::isnan(eval::state_counts(state, {}).accuracy()));
  // A sensor fault is counted apart, and never right.
  const std::vector<std::uint8_t> faulty = {0, eval::fault_state, 2, eval::fault_state, 1};
  const auto f2 = eval::state_counts(faulty, label);
  BOOST_TEST(f2.fault == 2u);
  BOOST_TEST(f2.count[0] + f2.count[1] + f2.count[2] == 3u);
  BOOST_TEST(f2.right == 2u); // ticks 0 and 2
  // Neither a detection nor a false alarm in the detection rules.
  const std::vector<std::uint8_t> lab = {0, 2, 2, 0, 0},
                                  st = {0, eval::fault_state, 0, 0, eval::fault_state};
  const auto ev = eval::detection_events(lab, st);
  BOOST_TEST(ev.detected_at.size() == 1u);
  BOOST_TEST(ev.detected_at[0] == -1);
  BOOST_TEST(ev.alarms.empty());
}

BOOST_AUTO_TEST_CASE(a_joints_windows_at_100_hz_are_its_samples) {
  // 100 Hz: a window is 10 samples, 5 before its decision point; decision points on samples only.
  const dsp::WindowSpec spec{10, 5, 10};
  const TorqueLog log = ramp(60, 10, 30, 34); // Collision at 300..330 ms
  auto tensor = dsp::make_window_tensor("profile", {});
  Scripted net(tensor->shape(), {{0.2f, 0.2f, 0.6f}, {0.15f, 0.25f, 0.6f}, {0.6f, 0.3f, 0.1f}});
  const data::WindowRange q{3, 100, 400, 1};
  data::check_window_range(log, "L", spec, q);
  std::vector<double> us;
  const auto rows = data::classify_windows(log, q, spec, *tensor, net, 0.7f, &us);
  BOOST_TEST(rows.size() == 30u); // 100, 110, ..., 390
  BOOST_TEST(net.calls == 30u);
  BOOST_TEST(us.size() == 30u);
  for (std::size_t k = 0; k < rows.size(); ++k) {
    BOOST_TEST(rows[k].time_ms == std::int64_t(100 + 10 * k));
    BOOST_TEST(rows[k].joint == 3);
    BOOST_TEST(rows[k].name == data::window_file_name(3, rows[k].time_ms));
    BOOST_TEST(rows[k].truth == (rows[k].time_ms >= 300 && rows[k].time_ms < 340 ? 2 : 0));
  }
  // At Collision probability 0.7 neither 0.6 is a Collision: No Contact (0.2 = 0.2), Contact.
  BOOST_TEST(rows[0].predicted() == 0);
  BOOST_TEST(rows[1].predicted() == 1);
  BOOST_TEST(rows[2].predicted() == 0);
  // Without an operating point: the argmax (the script goes on from its start: 30 calls).
  const auto plain = data::classify_windows(log, q, spec, *tensor, net, 0.0f);
  for (const auto& r : plain) BOOST_TEST(r.called == -1);
  BOOST_TEST(plain[0].predicted() == 2);
  BOOST_TEST(plain[1].predicted() == 2);
  BOOST_TEST(plain[2].predicted() == 0);
  // The ranges a log has no windows for are refused, naming them.
  BOOST_TEST(test::error_of([&] {
               data::check_window_range(log, "L", spec, {3, 0, 100, 1});
             }).find("[0, 100) ms is outside L: its windows are centred on 50..550 ms") !=
             std::string::npos);
  BOOST_TEST(test::error_of([&] {
               data::check_window_range(log, "L", spec, {3, 200, 200, 1});
             }) == "--end (200) must be after --start (200)");
}

BOOST_AUTO_TEST_CASE(collisions_are_found_by_the_first_window_that_calls_them) {
  const dsp::WindowSpec spec{10, 5, 10};
  const TorqueLog log = ramp(60, 10, 30, 34); // onset 300 ms, 40 ms long
  std::vector<eval::Prediction> rows;
  for (std::int64_t t = 100; t < 400; t += 10)
    rows.push_back(
        {"w", t >= 320 ? std::vector<float>{0, 0, 1} : std::vector<float>{1, 0, 0}, -1, t, 3});
  const auto hits = data::window_hits(log, rows, spec, {3, 100, 400, 1}, 2);
  BOOST_REQUIRE(hits.size() == 1u);
  BOOST_TEST(hits[0].onset_ms == 300);
  BOOST_TEST(hits[0].duration_ms == 40);
  BOOST_REQUIRE(hits[0].window_ms.has_value());
  BOOST_TEST(*hits[0].window_ms == 320);
  // Complete one period after its last sample: 320 + 4 * 10 + 10 = 370 ms, 70 ms after onset.
  BOOST_TEST(hits[0].delay_ms() == 70);
  // Outside the range: not scored.
  BOOST_TEST(data::window_hits(log, rows, spec, {3, 100, 250, 1}, 2).empty());
}

BOOST_AUTO_TEST_CASE(the_files_predictions_go_to) {
  const test::TempDir dir;
  const std::string csv = (dir.path / "p.csv").string();
  data::write_predictions_csv(csv, {{"x.png", {0.25f, 0.5f, 0.25f}}, {"y.png", {0.1f, 0.2f, 0.7f}}},
                              {"No Contact", "Contact", "Collision"});
  BOOST_TEST(test::read_text(csv) == "path;class_id;label;p0;p1;p2\n"
                                     "x.png;1;Contact;0.25;0.5;0.25\n"
                                     "y.png;2;Collision;0.1;0.2;0.7\n");
  data::write_predictions_csv(csv, {{"w", {0.9f, 0.1f}, 0, 40, 3, -1}},
                              {"No Contact", "Collision"});
  BOOST_TEST(test::read_text(csv) == "path;class_id;label;p0;p1;time_ms;joint;true_class_id\n"
                                     "w;0;No Contact;0.9;0.1;40;3;0\n");
  // The loop's events: a found collision, a missed one, a false alarm (10 ms ticks).
  eval::DetectionEvents ev;
  ev.collisions = {{2, 4}, {6, 7}};
  ev.detected_at = {3, -1};
  ev.alarms = {8};
  const std::vector<std::int64_t> t = {0, 10, 20, 30, 40, 50, 60, 70, 80};
  data::write_events_csv((dir.path / "e.csv").string(), ev, t, 10);
  BOOST_TEST(test::read_text((dir.path / "e.csv").string()) ==
             "event;time_ms;duration_ms;found;delay_ms\n"
             "collision;20;20;1;10\ncollision;60;10;0;\nfalse_alarm;80;;;\n");
  // The loop's trace: per tick the joint most likely in collision among those classified.
  TorqueLog log = ramp(3, 1, 1, 2);
  rt::ReplayRun r;
  r.state = {0, 2, 1};
  r.cls = {-1, -1, 2, 1, 0, -1};
  r.p_collision = {0, 0, 0.25f, 0.5f, 0.125f, 0};
  data::write_loop_trace((dir.path / "t.csv").string(), log, r, 2, {0, 1, 1});
  BOOST_TEST(test::read_text((dir.path / "t.csv").string()) ==
             "time_ms;label;state;joint;class;p_collision;baseline_state\n"
             "0;0;0;;;;0\n1;2;2;1;1;0.5;1\n2;0;1;0;0;0.125;1\n");
}

BOOST_AUTO_TEST_CASE(the_loops_window_accuracy_and_a_slice_of_a_log) {
  // 2 joints, windows of 3 samples with the decision point their second: the window completed at
  // tick i is judged against the label of tick i - 1.
  const dsp::WindowSpec spec{3, 1, 1};
  rt::ReplayRun r;
  r.state = {0, 0, 0, 0, 0};
  r.cls = {-1, -1, -1, -1, 0, 2, 2, -1, 1, 1};
  const std::vector<std::uint8_t> label = {0, 0, 0, 3, 1};
  // tick 2 (label[1] = 0): 0 right, 2 wrong; tick 3 (label[2] = 0): 2 wrong; tick 4 (label[3] =
  // 3, Collision): 1, 1 wrong.
  BOOST_TEST(rt::window_accuracy(r, label, spec, 2) == 0.2);
  BOOST_TEST(std::isnan(rt::window_accuracy(r, {}, spec, 2)));
  TorqueLog log = ramp(6, 1, 2, 4);
  log.q = log.tau;
  log.keep(2, 5);
  BOOST_TEST((log.time_ms == std::vector<std::int64_t>{2, 3, 4}));
  BOOST_TEST((log.tau == std::vector<double>{2, 0.5, 3, 0.5, 4, 0.5}));
  BOOST_TEST(log.q == log.tau);
  BOOST_TEST((log.label == std::vector<std::uint8_t>{2, 2, 0}));
  log.keep(2, 99);
  BOOST_TEST(log.samples() == 1u);
}

BOOST_AUTO_TEST_CASE(images_are_a_folders_pngs_in_name_order) {
  const test::TempDir dir;
  for (const char* f : {"b.png", "a.png", "notes.txt"}) std::ofstream(dir.path / f) << "x";
  const auto items = data::image_inputs(dir.path.string(), "Test", {});
  BOOST_REQUIRE(items.size() == 2u);
  BOOST_TEST(items[0].path == (dir.path / "a.png").string());
  BOOST_TEST(items[1].truth == -1);
  fs::remove(dir.path / "a.png"), fs::remove(dir.path / "b.png");
  BOOST_TEST(test::error_of([&] { data::image_inputs(dir.path.string(), "Test", {}); }) ==
             dir.path.string() + ": no PNG images in it");
  std::ofstream(dir.path / "labels.csv") << "x";
  std::ofstream(dir.path / "Train.csv") << "x";
  BOOST_TEST(
      test::error_of([&] { data::image_inputs(dir.path.string(), "Test", {}); }) ==
      dir.path.string() +
          ": a thesis dataset without the split 'Test' (it has Train; pick one with --split)");
}

BOOST_AUTO_TEST_SUITE_END()
