// The real-time behaviour: inference and the streaming classifier allocate nothing (every global
// allocation is counted), debouncing, schedules, and every tick against the batch path.
#define BOOST_TEST_MODULE realtime
#include "cacc/core/any_network.hpp"
#include "cacc/core/random.hpp"
#include "cacc/data/windows.hpp"
#include "cacc/realtime/calibrate.hpp"
#include "cacc/realtime/counting_allocator.hpp"
#include "cacc/realtime/replay.hpp"
#include "cacc/realtime/stream.hpp"
#include "cacc/realtime/thread.hpp"
#include "common.hpp"
#include "error_of.hpp"

#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <fstream>
#include <functional>
#include <limits>
#include <tuple>

using namespace cacc;

using ThesisNetwork = Network<models::ThesisNet>;
static_assert(noexcept(std::declval<ThesisNetwork&>().forward(
    std::declval<std::span<const float, 3072>>(), std::declval<std::span<float, 3>>())));
static_assert(noexcept(std::declval<ThesisNetwork&>().forward_batch(
    std::declval<std::span<const float>>(), std::declval<std::span<float>>())));

using rt::allocations_during;

BOOST_AUTO_TEST_SUITE(allocation)

BOOST_AUTO_TEST_CASE(the_counter_counts) {
  BOOST_TEST(allocations_during([] {
               int* p = new int(1);
               asm volatile("" : : "r"(p) : "memory"); // keep the compiler from eliding it
               delete p;
             }) == 1);
  BOOST_TEST(allocations_during([] { std::vector<float> v(100); }) == 1);
}

BOOST_AUTO_TEST_CASE(forward_allocates_nothing) {
  using Net = models::ThesisNet;
  const auto m = io::load_model(test::fixture("thesis_net.model.h5"), Net::topology());
  auto net = make_network<Net>(m.weights);
  auto scalar = make_network<Net, Scalar>(m.weights);
  const auto ref = test::load_reference("thesis_net");
  std::vector<float> y(ref.n * 3);
  std::array<float, 3> one{};
  const long n = allocations_during([&] {
    for (int r = 0; r < 10; ++r) {
      net->forward(std::span<const float, 3072>(ref.x.data(), 3072), one);
      net->forward_batch(ref.x, y);
    }
    scalar->forward(std::span<const float, 3072>(ref.x.data(), 3072), one);
  });
  BOOST_TEST(n == 0);
  BOOST_TEST(std::abs(one[0] - ref.y[0]) < 1e-4f); // and it computed something real
}

// A batch split over threads is the one-thread batch, bit for bit, for every split (fewer samples
// than threads included), and a call allocates nothing on any thread.
BOOST_AUTO_TEST_CASE(batch_over_threads_is_the_one_thread_batch_and_allocates_nothing) {
  using Net = models::ThesisNet;
  const auto m = io::load_model(test::fixture("thesis_net.model.h5"), Net::topology());
  const auto ref = test::load_reference("thesis_net");
  NetworkModel<Net> one(m.weights), two(m.weights, 2), three(m.weights, 3);
  BOOST_TEST(two.threads() == 2);
  std::vector<float> y1(ref.n * 3), y2(ref.n * 3, -1.0f), y3(ref.n * 3, -1.0f);
  BOOST_TEST(one.forward_batch(ref.x, y1) == ref.n);
  for (std::size_t i = 0; i < y1.size(); ++i) BOOST_TEST(std::abs(y1[i] - ref.y[i]) < 1e-4f);
  for (std::size_t n : {std::size_t(1), std::size_t(2), ref.n - 1, ref.n}) {
    std::fill(y2.begin(), y2.end(), -1.0f), std::fill(y3.begin(), y3.end(), -1.0f);
    std::size_t done2 = 0, done3 = 0;
    const std::span<const float> x(ref.x.data(), n * Net::input_shape::size);
    const long allocations = allocations_during([&] {
      for (int r = 0; r < 5; ++r)
        done2 = two.forward_batch(x, y2), done3 = three.forward_batch(x, y3);
    });
    BOOST_TEST(allocations == 0);
    BOOST_TEST(done2 == n);
    BOOST_TEST(done3 == n);
    for (std::size_t i = 0; i < n * 3; ++i) {
      BOOST_TEST(y2[i] == y1[i]); // the same kernels on the same sample: the same bits
      BOOST_TEST(y3[i] == y1[i]);
    }
    for (std::size_t i = n * 3; i < y2.size(); ++i) BOOST_TEST(y2[i] == -1.0f); // nothing past n
  }
}

// An ensemble's output is the mean of its members' probabilities, each member run on its own
// (one sample at a time, summed in double); batches longer than its scratch block included, and a
// call allocates nothing.
BOOST_AUTO_TEST_CASE(an_ensemble_averages_its_members_and_allocates_nothing) {
  using Net = models::ProfileNet;
  const auto t = Net::topology();
  const std::vector<Weights> w{Weights::random(t, 11), Weights::random(t, 12),
                               Weights::random(t, 13)};
  std::vector<std::unique_ptr<AnyNetwork>> members;
  for (const auto& m : w) members.push_back(std::make_unique<NetworkModel<Net>>(m, 2));
  EnsembleNetwork ens(std::move(members));
  BOOST_TEST(ens.members() == 3u);
  const std::size_t n = EnsembleNetwork::chunk + 37, in = Net::input_shape::size;
  std::vector<float> x(n * in), y(n * 3, -1.0f);
  Rng r(4);
  for (auto& v : x) v = float(r.uniform(-1, 1));
  std::size_t done = 0;
  const long allocations = allocations_during([&] { done = ens.forward_batch(x, y); });
  BOOST_TEST(allocations == 0);
  BOOST_TEST(done == n);
  std::vector<std::unique_ptr<Network<Net>>> single;
  for (const auto& m : w) single.push_back(make_network<Net>(m));
  double spread = 0; // how far apart the members are: the mean must not be any one of them
  for (std::size_t i = 0; i < n; ++i) {
    std::array<double, 3> mean{};
    std::array<std::array<float, 3>, 3> p{};
    for (std::size_t m = 0; m < 3; ++m) {
      single[m]->forward(std::span<const float, Net::input_shape::size>(x.data() + i * in, in),
                         p[m]);
      for (std::size_t c = 0; c < 3; ++c) mean[c] += p[m][c] / 3.0;
    }
    spread = std::max(spread, double(std::abs(p[0][0] - p[1][0])));
    for (std::size_t c = 0; c < 3; ++c) BOOST_TEST(std::abs(y[i * 3 + c] - mean[c]) < 1e-6);
  }
  BOOST_TEST(spread > 0.01);
  std::vector<std::unique_ptr<AnyNetwork>> mixed;
  mixed.push_back(std::make_unique<NetworkModel<Net>>(w[0]));
  mixed.push_back(std::make_unique<NetworkModel<models::ProfileAbsNet>>(
      Weights::random(models::ProfileAbsNet::topology(), 1)));
  BOOST_CHECK_THROW(EnsembleNetwork(std::move(mixed)), Error);
}

// Every thread's task runs exactly once per call, call after call.
BOOST_AUTO_TEST_CASE(worker_pool_runs_each_thread_once_per_call) {
  WorkerPool pool(3);
  std::array<std::atomic<int>, 3> runs{};
  for (int call = 1; call <= 2000; ++call) {
    pool.run(
        [](void* ctx, int t) noexcept {
          static_cast<std::array<std::atomic<int>, 3>*>(ctx)->at(std::size_t(t)).fetch_add(1);
        },
        &runs);
    bool all = true; // run() returned: every task of this call has finished
    for (auto& r : runs) all = all && r.load() == call;
    if (!all) BOOST_FAIL("call " << call << ": a task missing or run twice");
  }
  static_assert(noexcept(pool.run(nullptr, nullptr)));
}

BOOST_AUTO_TEST_SUITE_END()

BOOST_AUTO_TEST_SUITE(realtime)

// Hand-worked: confirm Contact after 2, Collision after 3 consecutive windows of one joint, hold 5.
BOOST_AUTO_TEST_CASE(debouncing_confirms_rises_holds_and_falls) {
  rt::Debouncer<2> d(rt::DebounceConfig{{1, 2, 3}, 5});
  // tick: joint, class -> expected arm state after the tick
  const struct {
    int joint, cls, state;
  } seq[] = {
      {0, 2, 0},            // joint 0: a first Collision window confirms nothing (Contact needs 2)
      {1, 2, 0},            // joint 1: its first; runs are per joint
      {0, 2, 1},            // joint 0: 2 windows >= Contact -> Contact
      {0, 1, 1},            // the Collision run of joint 0 breaks; Contact goes on
      {0, 2, 1}, {0, 2, 1}, // Collision runs 1, 2
      {0, 3, 2},            // tick 6: 3 (Contact+Collision) counts as a Collision: run 3
      {0, 1, 2}, {0, 1, 2}, // Contact confirmed on ticks 7 and 8; Collision held
      {1, 0, 2}, {1, 0, 2}, // held for 5 ticks after tick 6 ...
      {1, 0, 1},            // ... tick 11: Collision released, Contact (tick 8) still held
      {1, 0, 1},            // tick 12
      {1, 0, 0},            // tick 13: 5 ticks after the last Contact confirmation
  };
  std::int64_t t = 0;
  for (const auto& s : seq) {
    d.classified(s.joint, s.cls, t);
    BOOST_TEST(d.update(t) == s.state, "tick " << t);
    ++t;
  }
}

using Stream = rt::StreamingClassifier<models::ThesisNet, dsp::repr::Thesis, 7>;
static_assert(noexcept(std::declval<Stream&>().push(std::declval<std::span<const double, 7>>())));

/// A 7-joint torque signal with some structure (tones, steps) and its ticks.
std::vector<double> signal(std::size_t ticks) {
  std::vector<double> v(ticks * 7);
  Rng r(3);
  for (std::size_t i = 0; i < ticks; ++i)
    for (std::size_t j = 0; j < 7; ++j)
      v[i * 7 + j] = 0.3 * std::sin(0.05 * double(i * (j + 1))) + 0.05 * r.normal() +
                     ((i / 700) % 3 == 1 ? 2.0 : 0.0);
  return v;
}

/// signal(ticks) as a 7-joint log at 1 kHz.
io::TorqueLog log_of(std::size_t ticks) {
  io::TorqueLog log;
  log.tau = signal(ticks);
  log.joint_ids = {1, 2, 3, 4, 5, 6, 7};
  log.joint_names.assign(7, "j");
  for (std::size_t i = 0; i < ticks; ++i) log.time_ms.push_back(std::int64_t(i));
  return log;
}

BOOST_AUTO_TEST_CASE(push_allocates_nothing_even_for_a_long_log) {
  const auto m =
      io::load_model(test::fixture("thesis_net.model.h5"), models::ThesisNet::topology());
  auto s = std::make_unique<Stream>(m.weights);
  auto tau = signal(3000);
  tau[120 * 7 + 2] = NAN; // a fault on the way
#ifdef CACC_SANITIZED
  // The sanitizer build's network is 40 times slower (23 ms): there three times as long.
  const std::size_t base = 150, longer = 3;
#else
  const std::size_t base = 3000, longer = 10;
#endif
  for (const std::size_t ticks : {base, longer * base}) { // and several times as long
    long classified = 0;
    const long n = allocations_during([&] {
      for (std::size_t i = 0; i < ticks; ++i) {
        const std::size_t k = i % base;
        classified +=
            s->push(std::span<const double, 7>(tau.data() + k * 7, 7)).classified_joint >= 0;
      }
    });
    BOOST_TEST(n == 0);
    BOOST_TEST(classified > long(ticks) - 100); // it did classify, every tick once warm
  }
}

BOOST_AUTO_TEST_CASE(each_tick_classifies_the_next_joint_on_its_last_100_samples) {
  // Against the batch path: the window cut from the log by data::window_at, the same tensor code,
  // and a separate network.
  const auto m =
      io::load_model(test::fixture("thesis_net.model.h5"), models::ThesisNet::topology());
  auto s = std::make_unique<Stream>(m.weights);
  auto net = make_network<models::ThesisNet>(m.weights);
  dsp::WindowTensor<dsp::repr::Thesis> tensor;
#ifdef CACC_SANITIZED
  const std::size_t ticks = 250; // two forward passes a tick at 23 ms each
#else
  const std::size_t ticks = 400;
#endif
  const io::TorqueLog log = log_of(ticks);
  std::vector<double> w(100);
  std::vector<float> x(3072);
  std::array<float, 3> want{};
  int checked = 0;
  for (std::size_t i = 0; i < ticks; ++i) {
    const auto t = s->push(std::span<const double, 7>(log.tau.data() + i * 7, 7));
    if (i < 99) {
      BOOST_TEST(t.classified_joint == -1);
      continue;
    }
    BOOST_TEST_REQUIRE(t.classified_joint == int((i - 99) % 7));
    // The window [i - 99, i]: decision point i - 49 with the thesis's lead of 50.
    data::window_at(log, std::size_t(t.classified_joint), std::int64_t(i) - 49, {}, w);
    tensor.compute(w, x.data());
    net->forward(std::span<const float, 3072>(x), want);
    const auto got = s->probabilities(t.classified_joint);
    for (int k = 0; k < 3; ++k) BOOST_TEST(got[std::size_t(k)] == want[std::size_t(k)]);
    ++checked;
  }
  BOOST_TEST(checked == int(ticks) - 99);
}

BOOST_AUTO_TEST_CASE(non_finite_samples_are_held_and_flagged) {
  const auto m =
      io::load_model(test::fixture("thesis_net.model.h5"), models::ThesisNet::topology());
  auto a = std::make_unique<Stream>(m.weights), b = std::make_unique<Stream>(m.weights);
  auto tau = signal(300), held = tau;
  tau[150 * 7 + 3] = NAN, tau[151 * 7 + 3] = INFINITY;
  held[150 * 7 + 3] = held[151 * 7 + 3] = held[149 * 7 + 3]; // what the policy promises
  for (std::size_t i = 0; i < 300; ++i) {
    const auto ta = a->push(std::span<const double, 7>(tau.data() + i * 7, 7));
    const auto tb = b->push(std::span<const double, 7>(held.data() + i * 7, 7));
    BOOST_TEST(ta.fault == (i >= 150 && i < 251), "tick " << i); // while inside the window
    BOOST_TEST(!tb.fault);
    // The state of a faulty tick is the fault, never a class; after it, the debounced state of
    // the held values (what the clean stream says).
    BOOST_TEST(ta.state == (ta.fault ? int(rt::fault_state) : tb.state), "tick " << i);
    BOOST_TEST(a->state() == ta.state);
    if (ta.classified_joint >= 0)
      for (int k = 0; k < 3; ++k)
        BOOST_TEST(a->probabilities(ta.classified_joint)[std::size_t(k)] ==
                   b->probabilities(tb.classified_joint)[std::size_t(k)]);
  }
  BOOST_TEST(a->faults() == 2);
}

using ProfileStream = rt::StreamingClassifier<models::ProfileNet, dsp::repr::Profile, 7, 7>;
static_assert(
    noexcept(std::declval<ProfileStream&>().push(std::declval<std::span<const double, 7>>())));

/// Pushes every tick of `log` through the stream, counting allocations inside push(); from the
/// first full window (s.window() ticks) on calls check(tick index, Tick). Returns the allocations.
template <class Stream, class Check>
long push_log(Stream& s, const io::TorqueLog& log, Check check) {
  long allocations = 0;
  for (std::size_t i = 0; i < log.samples(); ++i) {
    typename Stream::Tick t;
    allocations += allocations_during(
        [&] { t = s.push(std::span<const double, 7>(log.tau.data() + i * 7, 7)); });
    if (i + 1 < std::size_t(s.window()))
      BOOST_TEST(t.classified == 0);
    else
      check(i, t);
  }
  return allocations;
}

/// Every joint's probabilities in the profile stream after the tick at `ms` against the batch
/// path: the window of `spec` cut from the log (window_at), the profile code, a separate network.
/// Returns the joints checked.
template <class Net>
int check_joints_against_batch(const ProfileStream& s, Net& net, const io::TorqueLog& log,
                               std::int64_t ms, const data::WindowSpec& spec) {
  dsp::ProfileTensor tensor;
  std::vector<double> w(std::size_t(spec.length));
  std::vector<float> x(tensor.size());
  std::array<float, 3> want{};
  for (int j = 0; j < 7; ++j) {
    data::window_at(log, std::size_t(j), ms, spec, w);
    tensor.compute(w, x.data());
    net.forward(std::span<const float, 258>(x), want);
    const auto got = s.probabilities(j);
    for (int k = 0; k < 3; ++k) BOOST_TEST(got[std::size_t(k)] == want[std::size_t(k)]);
  }
  return 7;
}

BOOST_AUTO_TEST_CASE(a_stuck_sensor_is_a_fault) {
  // Joint 3 reads exactly 0 from tick 50 on: with stuck_ticks 150 the 150th equal value (tick
  // 199) makes it a fault, to the end; a run of 149 is none; stuck_ticks 0 never calls it.
  using Small = rt::StreamingClassifier<models::ProfileNet, dsp::repr::Profile, 7, 1>;
  const auto m =
      io::load_model(test::fixture("profile_net.model.h5"), models::ProfileNet::topology());
  auto run = [&](std::size_t stuck_from, std::size_t stuck_to, std::int64_t stuck_ticks) {
    rt::StreamConfig cfg;
    cfg.stuck_ticks = stuck_ticks;
    auto s = std::make_unique<Small>(m.weights, cfg);
    auto tau = signal(260);
    for (std::size_t i = stuck_from; i < stuck_to; ++i) tau[i * 7 + 2] = 0.0;
    std::vector<bool> fault;
    for (std::size_t i = 0; i < 260; ++i)
      fault.push_back(s->push(std::span<const double, 7>(tau.data() + i * 7, 7)).fault);
    return fault;
  };
  const auto stuck = run(50, 260, 150);
  for (std::size_t i = 0; i < stuck.size(); ++i) BOOST_TEST(stuck[i] == (i >= 199), "tick " << i);
  for (bool f : run(50, 199, 150)) BOOST_TEST(!f);
  for (bool f : run(50, 260, 0)) BOOST_TEST(!f);
  // A live signal never repeats itself for long: the default (30 s) and a tight 5 ticks.
  for (bool f : run(0, 0, 5)) BOOST_TEST(!f);
  BOOST_TEST(rt::stream_config(ModelRecipe{}).stuck_ticks == 30000); // 1 kHz
  ModelRecipe r100;
  r100.window = dsp::WindowSpec{10, 5, 10};
  BOOST_TEST(rt::stream_config(r100).stuck_ticks == 3000); // 100 Hz
}

// ProfileNet is small enough to classify all 7 joints on every tick: each against the batch path
// (window_at, the profile code, a separate network), and still no allocation.
BOOST_AUTO_TEST_CASE(profile_net_classifies_every_joint_every_tick) {
  const auto m =
      io::load_model(test::fixture("profile_net.model.h5"), models::ProfileNet::topology());
  auto s = std::make_unique<ProfileStream>(m.weights);
  auto net = make_network<models::ProfileNet>(m.weights);
  const io::TorqueLog log = log_of(300);
  int checked = 0;
  const long allocations = push_log(*s, log, [&](std::size_t i, ProfileStream::Tick t) {
    BOOST_TEST_REQUIRE(t.classified == 7);
    checked += check_joints_against_batch(*s, *net, log, std::int64_t(i) - 49, {});
  });
  BOOST_TEST(checked == 201 * 7);
  BOOST_TEST(allocations == 0);
}

// A one-joint network's loop compiled for 7 joints runs a 6-joint arm (StreamConfig::joints, as
// the apps run any arm's log of up to 7 joints): tick by tick what a loop compiled for 6 does,
// round-robin and every joint every tick; the 7th value is never read (NaN there is no fault);
// the paced driver takes the 6-joint rows; an arm of 0 or 8 joints, or a whole-arm window of
// other than its own, is refused.
BOOST_AUTO_TEST_CASE(a_seven_joint_loop_runs_a_six_joint_arm) {
  const auto m =
      io::load_model(test::fixture("profile_net.model.h5"), models::ProfileNet::topology());
  const std::vector<double> seven = signal(400);
  std::vector<double> six; // the first 6 joints, and the same with a NaN 7th column
  std::vector<std::array<double, 7>> padded;
  for (std::size_t i = 0; i < 400; ++i) {
    six.insert(six.end(), seven.begin() + std::ptrdiff_t(i * 7),
               seven.begin() + std::ptrdiff_t(i * 7 + 6));
    std::array<double, 7> row{};
    std::copy_n(seven.begin() + std::ptrdiff_t(i * 7), 6, row.begin());
    row[6] = std::nan("");
    padded.push_back(row);
  }
  rt::StreamConfig cfg;
  cfg.joints = 6;
  auto compare = [&]<int PerTick>() {
    using In7 = rt::StreamingClassifier<models::ProfileNet, dsp::repr::Profile, 7, PerTick>;
    using In6 = rt::StreamingClassifier<models::ProfileNet, dsp::repr::Profile, 6,
                                        PerTick == 7 ? 6 : PerTick>;
    auto a = std::make_unique<In7>(m.weights, cfg);
    auto b = std::make_unique<In6>(m.weights, rt::StreamConfig{});
    BOOST_TEST(a->active_joints() == 6);
    int compared = 0;
    for (std::size_t i = 0; i < 400; ++i) {
      const auto ta = a->push(padded[i]);
      const auto tb = b->push(std::span<const double, 6>(six.data() + i * 6, 6));
      BOOST_TEST_REQUIRE(ta.classified == tb.classified, "tick " << i);
      BOOST_TEST(ta.classified_joint == tb.classified_joint);
      BOOST_TEST(ta.state == tb.state);
      BOOST_TEST(!ta.fault);
      for (int j = 0; j < 6; ++j) {
        const auto pa = a->probabilities(j), pb = b->probabilities(j);
        BOOST_TEST(std::equal(pa.begin(), pa.end(), pb.begin()), "tick " << i << " joint " << j);
      }
      compared += ta.classified;
    }
    BOOST_TEST(compared == 301 * (PerTick == 7 ? 6 : 1));
    BOOST_TEST(a->faults() == 0);
    // The paced driver, unpaced: 6 values a tick in, 6 joints a tick out.
    auto c = std::make_unique<In7>(m.weights, cfg);
    const rt::ReplayRun r = rt::replay(*c, six, 1000.0, false);
    BOOST_TEST(r.cls.size() == 400u * 6u);
    BOOST_TEST(r.fault_ticks == 0);
  };
  compare.template operator()<1>();
  compare.template operator()<7>();
  for (const int bad : {-1, 8}) {
    rt::StreamConfig c;
    c.joints = bad;
    BOOST_CHECK_THROW(ProfileStream(m.weights, c), Error);
  }
}

// The paced driver (realtime/replay.hpp) against the same log pushed by hand into a second
// stream: the same state, classes, Collision probabilities and faults tick by tick; its ticks
// allocate nothing (the hooks bracket exactly them); paced at 2 kHz, 300 ticks cannot end before
// 299 periods have passed.
BOOST_AUTO_TEST_CASE(the_paced_driver_replays_a_log_as_pushed_by_hand) {
  const auto m =
      io::load_model(test::fixture("profile_net.model.h5"), models::ProfileNet::topology());
  io::TorqueLog log = log_of(300);
  log.tau[150 * 7 + 3] = std::numeric_limits<double>::quiet_NaN(); // a fault on joint 3
  auto by_hand = std::make_unique<ProfileStream>(m.weights);
  std::vector<std::uint8_t> state, fault;
  std::vector<std::int8_t> cls;
  std::vector<float> p2;
  for (std::size_t i = 0; i < log.samples(); ++i) {
    const auto t = by_hand->push(std::span<const double, 7>(log.tau.data() + i * 7, 7));
    state.push_back(std::uint8_t(t.state)), fault.push_back(t.fault);
    for (int j = 0; j < 7; ++j) {
      const bool now = t.classified == 7;
      cls.push_back(now ? std::int8_t(by_hand->joint_class(j)) : std::int8_t(-1));
      p2.push_back(now ? by_hand->probabilities(j)[2] : 0.0f);
    }
  }
  auto driven = std::make_unique<ProfileStream>(m.weights);
  const auto t0 = std::chrono::steady_clock::now();
  const rt::ReplayRun r = rt::replay(
      *driven, log.tau, 2000.0, true, [] { rt::start_counting_allocations(); },
      [] { return rt::stop_counting_allocations(); });
  const double took = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  BOOST_TEST(r.state == state, boost::test_tools::per_element());
  BOOST_TEST(r.fault == fault, boost::test_tools::per_element());
  BOOST_TEST(r.cls == cls, boost::test_tools::per_element());
  BOOST_TEST(r.p_collision == p2, boost::test_tools::per_element());
  BOOST_TEST(r.fault_ticks == long(std::count(fault.begin(), fault.end(), 1)));
  BOOST_TEST(r.fault_ticks > 0);
  BOOST_TEST(r.allocations == 0);
  BOOST_TEST(r.latency_us.size() == log.samples());
  BOOST_TEST(took >= 299 / 2000.0); // paced: a tick every 0.5 ms, the first after one period
  // Not whole ticks, or no rate: refused before anything runs.
  BOOST_CHECK_THROW(rt::replay(*driven, std::span<const double>(log.tau.data(), 13), 1000.0, false),
                    std::invalid_argument);
  BOOST_CHECK_THROW(rt::replay(*driven, log.tau, 0.0, false), std::invalid_argument);
}

// A model trained at 500 Hz streams windows of 50 samples (StreamConfig::window): every joint on
// every tick against the batch path of a 500 Hz log (window_at with the 500 Hz window, the profile
// of those 50 samples, a separate network), and no allocation.
BOOST_AUTO_TEST_CASE(a_500_hz_stream_classifies_windows_of_50_samples) {
  const auto m =
      io::load_model(test::fixture("profile_net.model.h5"), models::ProfileNet::topology());
  rt::StreamConfig cfg;
  cfg.window = 50;
  auto s = std::make_unique<ProfileStream>(std::span<const Weights>(&m.weights, 1), cfg);
  BOOST_TEST(s->window() == 50);
  auto net = make_network<models::ProfileNet>(m.weights);
  io::TorqueLog log = log_of(200);
  log.sample_rate_hz = 500;
  for (std::size_t i = 0; i < log.samples(); ++i) log.time_ms[i] = std::int64_t(2 * i);
  // Decision point at the window's last sample: 49 samples (98 ms) after its first.
  const auto spec = data::window_spec_at(500, 98, "test");
  int checked = 0;
  const long allocations = push_log(*s, log, [&](std::size_t i, ProfileStream::Tick t) {
    BOOST_TEST_REQUIRE(t.classified == 7);
    checked += check_joints_against_batch(*s, *net, log, log.time_ms[i], spec);
  });
  BOOST_TEST(checked == 151 * 7);
  BOOST_TEST(allocations == 0);
  cfg.window = 129; // more than the ring buffer holds
  BOOST_TEST(test::error_of([&] {
               std::make_unique<ProfileStream>(std::span<const Weights>(&m.weights, 1), cfg);
             }).find("window is 2 to 128 samples, not 129") != std::string::npos);
}

// An ensemble in the stream: each window's probabilities are the mean of what each member's own
// stream gives on the same log, tick by tick, and still nothing is allocated.
BOOST_AUTO_TEST_CASE(an_ensemble_stream_averages_its_members_every_tick) {
  const auto t = models::ProfileNet::topology();
  const std::vector<Weights> w{Weights::random(t, 21), Weights::random(t, 22)};
  auto ens = std::make_unique<ProfileStream>(std::span<const Weights>(w), rt::StreamConfig{});
  auto a = std::make_unique<ProfileStream>(w[0]), b = std::make_unique<ProfileStream>(w[1]);
  const io::TorqueLog log = log_of(250);
  int checked = 0, disagree = 0;
  long allocations = 0;
  for (std::size_t i = 0; i < log.samples(); ++i) {
    const std::span<const double, 7> tau(log.tau.data() + i * 7, 7);
    allocations += allocations_during([&] { ens->push(tau); });
    a->push(tau), b->push(tau);
    if (i < 99) continue;
    for (int j = 0; j < 7; ++j) {
      const auto pe = ens->probabilities(j), pa = a->probabilities(j), pb = b->probabilities(j);
      for (std::size_t k = 0; k < 3; ++k) {
        BOOST_TEST(std::abs(pe[k] - (pa[k] + pb[k]) / 2) < 1e-6f);
        disagree += std::abs(pa[k] - pb[k]) > 1e-3f;
      }
      ++checked;
    }
  }
  BOOST_TEST(checked == 151 * 7);
  BOOST_TEST(disagree > 0); // two different members
  BOOST_TEST(allocations == 0);
}

template <class N, class R>
struct ArmCase {
  using Net = N;
  using Repr = R;
  using Stream = rt::StreamingClassifier<N, R, 7, 1>;
  static_assert(Stream::whole_arm);
  static_assert(noexcept(std::declval<Stream&>().push(std::declval<std::span<const double, 7>>())));
};
using ArmCases = std::tuple<ArmCase<models::ProfileArmNet, dsp::repr::ProfileArm<7>>,
                            ArmCase<models::ProfileArmDetrendNet, dsp::repr::ProfileArmDetrend<7>>>;

// A whole-arm window: all 7 joints in one profile, classified every tick, one class for the arm;
// against the batch path (window_at for each joint, the profile code, a separate network).
BOOST_AUTO_TEST_CASE_TEMPLATE(arm_nets_classify_the_whole_arm_every_tick, C, ArmCases) {
  using Net = typename C::Net;
  using ArmStream = typename C::Stream;
  const Weights wts = Weights::random(Net::topology(), 5);
  auto s = std::make_unique<ArmStream>(wts);
  auto net = make_network<Net>(wts);
  dsp::ProfileTensor tensor(C::Repr::params);
  BOOST_TEST(tensor.size() == Net::input_shape::size);
  const io::TorqueLog log = log_of(300);
  std::vector<double> w(700);
  std::vector<float> x(tensor.size());
  std::array<float, 3> want{};
  int checked = 0;
  const long allocations = push_log(*s, log, [&](std::size_t i, typename ArmStream::Tick t) {
    BOOST_TEST_REQUIRE(t.classified_joint == 0);
    BOOST_TEST_REQUIRE(t.classified == 7);
    for (std::size_t j = 0; j < 7; ++j)
      data::window_at(log, j, std::int64_t(i) - 49, {}, std::span<double>(w.data() + j * 100, 100));
    tensor.compute(w, x.data());
    net->forward(std::span<const float, Net::input_shape::size>(x), want);
    const int cls = int(std::max_element(want.begin(), want.end()) - want.begin());
    for (int j = 0; j < 7; ++j) {
      const auto got = s->probabilities(j);
      for (int k = 0; k < 3; ++k) BOOST_TEST(got[std::size_t(k)] == want[std::size_t(k)]);
      BOOST_TEST(s->joint_class(j) == cls);
    }
    ++checked;
  });
  BOOST_TEST(checked == 201);
  BOOST_TEST(allocations == 0);
  // A whole-arm window holds exactly its joints: 6 of them are refused.
  rt::StreamConfig six;
  six.joints = 6;
  BOOST_TEST(test::error_of([&] { ArmStream(wts, six); }).find("takes 7 joints, not 6") !=
             std::string::npos);
}

// The operating point as a model file records it: written and read back, refused when it
// cannot run, and applied to a StreamConfig with the model's preprocessing.
BOOST_AUTO_TEST_CASE(operating_point_round_trip_and_refusals) {
  const rt::OperatingPoint p{0.9f, 3, 5, 250};
  const std::string text = rt::to_string(p);
  BOOST_TEST(text == "collision_probability=0.9;confirm_contact=3;confirm_collision=5;hold_ms=250");
  BOOST_TEST((rt::parse_operating_point(text, "m.h5") == p));
  // Keys in any order; absent keys keep the loop's defaults (those of DebounceConfig).
  const auto q = rt::parse_operating_point("hold_ms=7;collision_probability=0.25", "m.h5");
  BOOST_TEST(q.hold_ms == 7);
  BOOST_TEST(q.collision_probability == 0.25f);
  BOOST_TEST(q.confirm_contact == rt::DebounceConfig{}.confirm[1]);
  BOOST_TEST(q.confirm_collision == rt::DebounceConfig{}.confirm[2]);
  for (const auto& [bad, why] : std::initializer_list<std::pair<const char*, const char*>>{
           {"collision_probability=1.5", "collision_probability 1.5"},
           {"collision_probability=nan", "is not a finite number"},
           {"confirm_contact=0", "confirm_contact 0 is not in 1..100000"},
           {"hold_ms=-1", "hold_ms -1 is not in"},
           {"confirm_collision=5x", "'5x' is not an integer"},
           {"hold_ms=1;hold_ms=2", "hold_ms is given twice"},
           {"threshold=0.9", "unknown key 'threshold'"},
           {"0.9", "expected key=value pairs"}}) {
    const std::string e = test::error_of([&] { rt::parse_operating_point(bad, "m.h5"); });
    BOOST_TEST((e.rfind("m.h5: ", 0) == 0 && e.find(why) != std::string::npos), bad << ": " << e);
  }
  const rt::StreamConfig c = rt::stream_config(recipe_of(
      {{"operating_point", text}, {"preprocess", "size=16;clahe=0;clip_limit=40;tiles=8"}}, {},
      "m.h5"));
  BOOST_TEST(c.collision_probability == 0.9f);
  BOOST_TEST(c.confirm[1] == 3);
  BOOST_TEST(c.confirm[2] == 5);
  BOOST_TEST(c.hold_ticks == 250);
  BOOST_TEST(c.preprocess.size == 16);
  const rt::StreamConfig none = rt::stream_config(ModelRecipe{});
  BOOST_TEST(none.confirm == rt::DebounceConfig{}.confirm);
  BOOST_TEST(none.collision_probability == 0.0f);
}

// The loop's rule for a window's class: argmax, a Collision below the threshold falls to the
// likelier of the other two, a fourth class counts as Collision.
BOOST_AUTO_TEST_CASE(window_class_applies_the_collision_probability) {
  const float a[] = {0.1f, 0.3f, 0.6f}, b[] = {0.3f, 0.1f, 0.6f}, c[] = {0.1f, 0.2f, 0.3f, 0.4f};
  BOOST_TEST(rt::window_class(a, 0.0f) == 2);
  BOOST_TEST(rt::window_class(a, 0.6f) == 2); // reaches it
  BOOST_TEST(rt::window_class(a, 0.7f) == 1);
  BOOST_TEST(rt::window_class(b, 0.7f) == 0);
  BOOST_TEST(rt::window_class(c, 0.0f) == 2);
  BOOST_TEST(rt::window_class(c, 0.7f) == 2); // 0.3 + 0.4
  BOOST_TEST(rt::window_class(c, 0.8f) == 1);
}

// Calibration on a hand-built record of one joint over one minute (so false alarms a minute =
// alarms), held for 1 tick (the state is 2 exactly on the ticks a Collision is confirmed).
// Collisions A [10000, 10020) seen from 10004 for 27 windows at p = 0.97, B [30000, 30020) from
// 30002 for 6 at 0.92, C [50000, 50030) from 50010 for 2 at 0.99 then 9 at 0.85; false bursts
// F1 at 20000 (2 windows, 0.99), F2 at 40000 (4, 0.96), F3 at 45000 (10, 0.82). Worked out by
// hand: threshold 0 or 0.8 with 5 confirmations finds all three (delays 8, 6, 14) with 1 alarm
// (F3); 0.9 with 5 finds A and B with none; 0.9 with 3 finds A and B at delays 6 and 4 with 1.
BOOST_AUTO_TEST_CASE(calibration_finds_the_point_worked_out_by_hand) {
  const std::size_t n = 60000;
  std::vector<std::int64_t> time(n);
  std::vector<std::uint8_t> label(n, 0);
  std::vector<std::int8_t> cls(n, 0);
  std::vector<float> p(n, 0.01f);
  for (std::size_t i = 0; i < n; ++i) time[i] = std::int64_t(i);
  for (std::size_t i = 0; i < 99; ++i) cls[i] = -1; // before the first window
  auto label_run = [&](std::size_t b, std::size_t e) {
    std::fill(label.begin() + std::ptrdiff_t(b), label.begin() + std::ptrdiff_t(e), 2);
  };
  auto windows = [&](std::size_t from, std::size_t count, float prob) {
    for (std::size_t i = from; i < from + count; ++i) cls[i] = 2, p[i] = prob;
  };
  label_run(10000, 10020), windows(10004, 27, 0.97f);
  label_run(30000, 30020), windows(30002, 6, 0.92f);
  label_run(50000, 50030), windows(50010, 2, 0.99f), windows(50012, 9, 0.85f);
  windows(20000, 2, 0.99f), windows(40000, 4, 0.96f), windows(45000, 10, 0.82f);
  const rt::LoopTrace t{time, label, cls, p};
  const float thresholds[] = {0.0f, 0.8f, 0.9f, 0.95f};
  const int confirmations[] = {1, 3, 5, 8};
  rt::OperatingPoint base;
  base.hold_ms = 1;
  const auto rows = rt::sweep(std::span(&t, 1), thresholds, confirmations, base);
  BOOST_TEST_REQUIRE(rows.size() == 16u);
  // Found, alarms and median delay of every row, in the order of the sweep.
  const std::size_t found[] = {3, 3, 3, 2, 3, 3, 3, 2, 3, 2, 2, 1, 2, 1, 1, 1};
  const std::size_t alarms[] = {3, 2, 1, 1, 3, 2, 1, 1, 2, 1, 0, 0, 2, 1, 0, 0};
  const double median[] = {4, 6, 8, 17, 4, 6, 8, 17, 4, 6, 8, 11, 10, 6, 8, 11};
  for (std::size_t r = 0; r < rows.size(); ++r) {
    const auto& d = rows[r].detection;
    BOOST_TEST(d.collisions == 3u);
    BOOST_TEST(d.found() == found[r], "row " << r);
    BOOST_TEST(d.alarms == alarms[r], "row " << r);
    BOOST_TEST(d.delay_median() == median[r], "row " << r);
    BOOST_TEST(d.minutes == 1.0);
  }
  auto chosen = [&](double fa, double delay) -> std::pair<float, int> {
    const auto c = rt::choose(rows, fa, delay);
    if (!c) return {-1.0f, -1};
    return {rows[*c].point.collision_probability, rows[*c].point.confirm_collision};
  };
  // Recall first; of 0 and 0.8 with 5 (equal in everything else) the higher threshold.
  BOOST_TEST((chosen(1.0, 20) == std::pair{0.8f, 5}));
  BOOST_TEST((chosen(0.5, 20) == std::pair{0.9f, 5}));  // no alarm: A and B only
  BOOST_TEST((chosen(1.0, 7) == std::pair{0.9f, 3}));   // a 6 ms median, one alarm
  BOOST_TEST((chosen(0.0, 5) == std::pair{-1.0f, -1})); // nothing qualifies
  // No delay limit: the delay follows the data. Within 1 alarm a minute only rows 2 and 6 find
  // all three (8 ms each, one alarm): the higher threshold. Giving up to half the recall, row 9
  // (two found, 6 ms). With no alarm, row 10 alone finds two.
  auto fastest = [&](double fa, double slack) -> std::pair<float, int> {
    const auto c = rt::choose_fastest(rows, fa, slack);
    if (!c) return {-1.0f, -1};
    return {rows[*c].point.collision_probability, rows[*c].point.confirm_collision};
  };
  BOOST_TEST((fastest(1.0, rt::recall_slack) == std::pair{0.8f, 5}));
  BOOST_TEST((fastest(1.0, 0.5) == std::pair{0.9f, 3}));
  BOOST_TEST((fastest(0.0, rt::recall_slack) == std::pair{0.9f, 5}));
}

// A two-class network's outputs (No Contact, Collision) are read as class ids 0 and 2, and the
// loop's record of any number of joints replays through the same debouncing.
BOOST_AUTO_TEST_CASE(two_classes_and_any_joint_count) {
  const float a[] = {0.3f, 0.7f}, b[] = {0.6f, 0.4f};
  BOOST_TEST(rt::window_class(a, 0) == 2);
  BOOST_TEST(rt::window_class(b, 0) == 0);
  BOOST_TEST(rt::window_class(a, 0.8f) == 0); // below the Collision probability asked for
  BOOST_TEST(rt::window_class(a, 0.7f) == 2);
  // Six joints, one classified a tick in turn: joint 4's windows say Collision on ticks 40-70.
  const std::size_t n = 200, J = 6;
  std::vector<std::int64_t> time(n);
  std::vector<std::uint8_t> label(n, 0);
  std::vector<std::int8_t> cls(n * J, -1);
  std::vector<float> p(n * J, 0.0f);
  for (std::size_t i = 0; i < n; ++i) {
    time[i] = std::int64_t(i) * 10;
    const std::size_t j = i % J;
    const bool hit = j == 4 && i >= 40 && i < 70;
    cls[i * J + j] = hit ? 2 : 0, p[i * J + j] = hit ? 0.9f : 0.1f;
  }
  const rt::LoopTrace t{time, label, cls, p, 10};
  rt::OperatingPoint op;
  op.confirm_collision = 2, op.hold_ms = 10; // one tick at 100 Hz
  const auto s = rt::collision_states(t, op);
  // Joint 4 is classified on ticks 40, 46, 52, 58, 64: its second Collision on tick 46.
  for (std::size_t i = 0; i < n; ++i)
    BOOST_TEST(int(s[i]) == ((i == 46 || i == 52 || i == 58 || i == 64) ? 2 : 0), "tick " << i);
}

BOOST_AUTO_TEST_SUITE_END()

// The real-time setup of a loop's thread (realtime/thread.hpp), each case in a child process so
// that the test's own scheduling and rights stay as they were.
BOOST_AUTO_TEST_SUITE(thread_setup)

namespace {
#ifdef CACC_SANITIZED
constexpr bool sanitized_build = true;
#else
constexpr bool sanitized_build = false;
#endif
/// Runs `f` in a child process; its return value (0: every check held) is the exit code.
int in_child(const std::function<int()>& f) {
  std::fflush(nullptr);
  const pid_t pid = fork();
  if (pid == 0) _exit(f());
  int st = 0;
  waitpid(pid, &st, 0);
  return WIFEXITED(st) ? WEXITSTATUS(st) : 100;
}
bool has(const std::string& s, const char* p) { return s.find(p) != std::string::npos; }
long locked_kib() { // VmLck of /proc/self/status
  std::ifstream in("/proc/self/status");
  for (std::string l; std::getline(in, l);)
    if (l.rfind("VmLck:", 0) == 0) return std::stol(l.substr(6));
  return -1;
}
} // namespace

// Without the rights (a user without capabilities, rtprio and memlock limits 0) each step is
// refused, naming the step, the right it needs and the limit in force.
BOOST_AUTO_TEST_CASE(refusals_name_the_missing_right) {
  const int bad = in_child([] {
    if (geteuid() == 0 && (setgid(65534) != 0 || setuid(65534) != 0)) return 1;
    const rlimit zero{0, 0};
    if (setrlimit(RLIMIT_RTPRIO, &zero) != 0 || setrlimit(RLIMIT_MEMLOCK, &zero) != 0) return 2;
    int fails = 0;
    auto r = rt::apply_realtime({10, -1, false, 4096});
    fails |= (r || std::string(r.failed) != "sched_setscheduler" || r.error != EPERM) << 2;
    fails |= !has(r.message(), "SCHED_FIFO priority 10 needs root, CAP_SYS_NICE") << 3;
    fails |= !has(r.message(), "ulimit -r is 0") << 4;
#ifndef CACC_SANITIZED // the sanitizers' shadow memory is no memory to lock
    r = rt::apply_realtime({10, -1, true, 4096});
    fails |= (r || std::string(r.failed) != "mlockall") << 5;
    fails |= !has(r.message(), "needs CAP_IPC_LOCK") << 6;
    fails |= !has(r.message(), "ulimit -l is 0 KiB") << 6;
#endif
    fails |= sched_getscheduler(0) != SCHED_OTHER; // nothing was half applied
    return fails;
  });
  BOOST_TEST(bad == 0, "failed checks, bit mask: " << bad);
}

BOOST_AUTO_TEST_CASE(absurd_requests_are_refused) {
  auto r = rt::apply_realtime({100, -1, false, 0});
  BOOST_TEST(!r);
  BOOST_TEST(std::string(r.failed) == "sched_setscheduler");
  BOOST_TEST(r.error == EINVAL);
  const int cpus = int(sysconf(_SC_NPROCESSORS_CONF));
  BOOST_TEST(in_child([cpus] {
               const auto c = rt::apply_realtime({0, cpus + 3, false, 0});
               return c || std::string(c.failed) != "sched_setaffinity" ||
                      !has(c.message(), "is not one this process may run on");
             }) == 0);
  BOOST_TEST(sched_getscheduler(0) == SCHED_OTHER);
}

// With the rights (root here; skipped, saying so, where the machine does not give them), the
// thread runs SCHED_FIFO at the priority asked, on the CPU asked, its memory locked; and
// leave_realtime gives all of it back.
BOOST_AUTO_TEST_CASE(with_the_rights_the_thread_is_fifo_pinned_and_locked) {
  const int rc = in_child([] {
    const auto r = rt::apply_realtime({10, 0, !sanitized_build, 64 * 1024});
    if (!r) return r.error == EPERM || r.error == ENOMEM ? 77 : 1;
    int fails = 0;
    sched_param p{};
    fails |= (sched_getscheduler(0) != SCHED_FIFO) << 1;
    fails |= (sched_getparam(0, &p) != 0 || p.sched_priority != 10) << 2;
    cpu_set_t set;
    CPU_ZERO(&set);
    fails |=
        (sched_getaffinity(0, sizeof set, &set) != 0 || CPU_COUNT(&set) != 1 || !CPU_ISSET(0, &set))
        << 3;
    if (!sanitized_build) fails |= (locked_kib() <= 0) << 4;
    rt::leave_realtime();
    fails |= (sched_getscheduler(0) != SCHED_OTHER) << 5;
    fails |= (locked_kib() != 0) << 6;
    return fails;
  });
  if (rc == 77) {
    BOOST_TEST_MESSAGE("skipped: this machine gives no SCHED_FIFO or memory-locking right");
    return;
  }
  BOOST_TEST(rc == 0, "failed checks, bit mask: " << rc);
}

BOOST_AUTO_TEST_SUITE_END()

// The recipe a model travels with: written by to_metadata, read by recipe_of into the same
// value; absent keys are the thesis's; flags override an operating point's parts in one place.
BOOST_AUTO_TEST_CASE(recipe_round_trip_and_overrides) {
  ModelRecipe r;
  r.representation = "profile_arm_detrend";
  r.preprocess.clahe = false, r.preprocess.size = 16;
  r.window = dsp::window_spec_at(500, 90, "r");
  r.classes = {"No Contact", "Collision"};
  r.operating_point = rt::OperatingPoint{0.8f, 2, 3, 150};
  const auto md = to_metadata(r);
  BOOST_TEST(md.at("sample_rate_hz") == "500");
  BOOST_TEST(md.at("window_lead") == "90");
  BOOST_TEST(md.at("operating_point") ==
             "collision_probability=0.8;confirm_contact=2;confirm_collision=3;hold_ms=150");
  BOOST_TEST((recipe_of(md, r.classes, "m.h5") == r));
  // 500 Hz, lead 90 ms: 50 samples, the decision point at sample 45.
  BOOST_TEST(recipe_of(md, {}, "m.h5").window.length == 50);
  BOOST_TEST(recipe_of(md, {}, "m.h5").window.lead == 45);

  const ModelRecipe thesis = recipe_of({{"trained_with", "x"}}, {}, "m.h5");
  BOOST_TEST(thesis.representation == "thesis");
  BOOST_TEST(thesis.window.length == 100);
  BOOST_TEST(thesis.window.lead == 50);
  BOOST_TEST(!thesis.operating_point);

  // with_recipe keeps the provenance and drops a recorded point the recipe no longer has.
  ModelRecipe bare = r;
  bare.operating_point.reset();
  const auto merged = with_recipe({{"seed", "3"}, {"operating_point", "hold_ms=5"}}, bare);
  BOOST_TEST(merged.at("seed") == "3");
  BOOST_TEST(merged.count("operating_point") == 0u);
  BOOST_TEST(merged.at("representation") == "profile_arm_detrend");

  // Only the parts given change; the result is checked.
  OperatingPointOverride o;
  BOOST_TEST((with_operating_point(r, o, "flags") == r));
  o.hold_ms = 40;
  const ModelRecipe held = with_operating_point(r, o, "flags");
  BOOST_TEST(held.operating_point->hold_ms == 40);
  BOOST_TEST(held.operating_point->confirm_collision == 3);
  BOOST_TEST(held.operating_point->collision_probability == 0.8f);
  // A model without a point takes the loop's defaults for the parts not given.
  const ModelRecipe from_default = with_operating_point(bare, o, "flags");
  BOOST_TEST(from_default.operating_point->confirm_collision ==
             rt::OperatingPoint{}.confirm_collision);
  o.confirm_contact = 0;
  BOOST_TEST(test::error_of([&] {
               with_operating_point(r, o, "the flags");
             }).find("the flags: confirm_contact 0 is not in 1..100000") == 0u);

  // The loop's configuration: the point's hold in ticks of the model's 2 ms period.
  const rt::StreamConfig c = rt::stream_config(held);
  BOOST_TEST(c.window == 50);
  BOOST_TEST(c.hold_ticks == 20);
  BOOST_TEST(c.preprocess.size == 16);

  // Ensemble members must share the recipe's inputs and classes.
  ModelRecipe other = bare;
  other.classes = {"No Contact", "Contact", "Collision"};
  BOOST_TEST(test::error_of([&] { check_same_inputs(bare, "a.h5", other, "b.h5"); }) ==
             "b.h5: its class set is (No Contact, Contact, Collision), a.h5's (No Contact, "
             "Collision): an ensemble's networks must see the same windows");
  other = bare;
  other.window = dsp::window_spec_at(1000, 90, "r");
  BOOST_TEST(test::error_of([&] {
               check_same_inputs(bare, "a.h5", other, "b.h5");
             }).find("b.h5: its window is 100 samples, lead 90 ms, 1000 Hz") == 0u);
  BOOST_TEST(test::error_of([&] {
               recipe_of({{"representation", ""}}, {}, "m.h5");
             }) == "m.h5: representation is empty");
}

// A whole-arm model records its joints' ids; they are parsed strictly.
BOOST_AUTO_TEST_CASE(recipe_joint_ids) {
  ModelRecipe r;
  r.joint_ids = {3, 1, 2};
  BOOST_TEST(to_metadata(r).at("joint_ids") == "3 1 2");
  BOOST_TEST((recipe_of(to_metadata(r), {}, "m.h5").joint_ids == std::vector<int>{3, 1, 2}));
  BOOST_TEST(to_metadata(ModelRecipe{}).count("joint_ids") == 0u);
  for (const auto& [bad, why] : std::vector<std::pair<std::string, std::string>>{
           {"1 1", "m.h5: joint_ids: joint id 1 appears twice"},
           {"1 x", "m.h5: joint_ids: 'x' is not an integer"},
           {"-1", "m.h5: joint_ids: joint id -1 is not in 0..1000000"},
           {"", "m.h5: joint_ids is empty"}}) {
    const std::string e = test::error_of([&] { recipe_of({{"joint_ids", bad}}, {}, "m.h5"); });
    BOOST_TEST(e.find(why) == 0u, bad << ": " << e);
  }
  ModelRecipe other = r;
  other.joint_ids = {1, 2, 3};
  BOOST_TEST(test::error_of([&] {
               check_same_inputs(r, "a.h5", other, "b.h5");
             }).find("b.h5: its joint set is (1 2 3), a.h5's (3 1 2)") == 0u);
}
