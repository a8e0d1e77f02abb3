// A minimal control loop: every sample period of the model (1 ms at 1 kHz, 10 ms at 100 Hz;
// absolute deadlines), read the arm's joint torques (as many joints as the model reads: 7 for
// the shipped model, 6 for a UR or Doosan arm's), push them into the streaming classifier, react
// to its debounced state. The torques here are synthetic (motion noise, a wiping contact from
// 1.0 s, an impact at 2.0 s); a robot reads its observer instead.
//   control_loop [ticks [max_tick_us [rt_priority [cpu]]]]
//   control_loop --torques FILE [max_tick_us]
// With rt_priority (1-99) the loop's thread locks memory and runs at that SCHED_FIFO priority,
// pinned to `cpu` when given (docs/realtime.md); without the rights it says which and exits 1.
// It fails (exit 1) when the impact is not reported as a Collision within 100 ms (200 ms below
// 1 kHz), or when a tick took longer than max_tick_us (default: the sample period).
// With --torques the ticks read a recording of the robot's own instead, one line a tick holding
// the joints' torques (separated by white space or commas, e.g. the tau_ext columns of a CSV
// log cut out with `cut`), as fast as they go: every state change is printed, and it fails only
// on a line it cannot read or a tick slower than max_tick_us.
#include CACC_MODEL_HEADER

#include "cacc/realtime/stream.hpp"
#include "cacc/realtime/thread.hpp"

#include <time.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <memory>

namespace model = cacc_model;

/// Reads line `line` of a torque file into tau: J numbers separated by white space or commas.
template <std::size_t J>
bool parse_torques(char* text, std::array<double, J>& tau) {
  char* p = text;
  for (std::size_t j = 0; j < J; ++j) {
    while (*p == ' ' || *p == '\t' || *p == ',') ++p;
    char* end = nullptr;
    tau[j] = std::strtod(p, &end);
    if (end == p) return false;
    p = end;
  }
  while (*p == ' ' || *p == '\t' || *p == ',' || *p == '\r' || *p == '\n') ++p;
  return *p == '\0';
}

int main(int argc, char** argv) {
  constexpr int J = model::joints;
  constexpr long period_ms = long(1000.0 / model::sample_rate_hz + 0.5);
  if (argc > 2 && std::strcmp(argv[1], "--torques") == 0) { // a recording, one line a tick
    const double max_us = argc > 3 ? std::atof(argv[3]) : 1000.0 * double(period_ms);
    std::FILE* f = std::fopen(argv[2], "r");
    if (!f) {
      std::printf("error: %s: cannot read it\n", argv[2]);
      return 1;
    }
    using Classifier = cacc::rt::StreamingClassifier<model::Net, model::Representation, J>;
    cacc::rt::StreamConfig cfg;
    cfg.preprocess = cacc::dsp::parse_preprocess(model::preprocess);
    cfg.window = model::window_samples;
    cfg.stuck_ticks = cacc::rt::default_stuck_ms / period_ms; // as cacc-replay's default
    if constexpr (model::has_operating_point) {
      cfg.collision_probability = model::collision_probability;
      cfg.confirm[1] = model::confirm_contact, cfg.confirm[2] = model::confirm_collision;
      cfg.hold_ticks = model::hold_ticks;
    }
    auto clf = std::make_unique<Classifier>(model::weights(), cfg);
    std::array<double, J> tau{};
    char line[4096];
    long t = 0, changes = 0;
    int state = 0;
    double worst_us = 0;
    while (std::fgets(line, sizeof line, f)) {
      if (!parse_torques(line, tau)) {
        std::printf("error: %s line %ld: not %d numbers (the joints' torques, in the model's "
                    "joint order)\n",
                    argv[2], t + 1, J);
        std::fclose(f);
        return 1;
      }
      timespec a{}, b{};
      clock_gettime(CLOCK_MONOTONIC, &a);
      const auto r = clf->push(tau);
      clock_gettime(CLOCK_MONOTONIC, &b);
      worst_us = std::max(worst_us,
                          double(b.tv_sec - a.tv_sec) * 1e6 + double(b.tv_nsec - a.tv_nsec) / 1e3);
      if (r.state != state) {
        std::printf("tick %ld: %s -> %s\n", t, model::state_name(state),
                    model::state_name(r.state));
        state = r.state, ++changes;
      }
      ++t;
    }
    std::fclose(f);
    std::printf("ticks=%ld max_tick_us=%.1f state_changes=%ld\n", t, worst_us, changes);
    if (worst_us > max_us) {
      std::printf("error: the slowest tick took %.1f us (allowed: %.1f)\n", worst_us, max_us);
      return 1;
    }
    return 0;
  }
  const long ticks = argc > 1 ? std::atol(argv[1]) : 3000 / period_ms;
  const double max_tick_us = argc > 2 ? std::atof(argv[2]) : 1000.0 * double(period_ms);
  constexpr long impact_at = 2000 / period_ms; // the tick of the impact at 2.0 s
  using Classifier = cacc::rt::StreamingClassifier<model::Net, model::Representation, J>;
  cacc::rt::StreamConfig cfg;
  cfg.preprocess = cacc::dsp::parse_preprocess(model::preprocess);
  cfg.window = model::window_samples;         // 100 ms at the model's rate (100 samples at 1 kHz)
  if constexpr (model::has_operating_point) { // the point the model was calibrated at
    cfg.collision_probability = model::collision_probability;
    cfg.confirm[1] = model::confirm_contact, cfg.confirm[2] = model::confirm_collision;
    cfg.hold_ticks = model::hold_ticks; // hold_ms in ticks of the model's rate
  }
  auto clf = std::make_unique<Classifier>(model::weights(), cfg); // all allocation happens here
  if (argc > 3) { // after the allocations: from here on nothing pages in or waits on others
    cacc::rt::RealtimeSetup rts;
    rts.priority = std::atoi(argv[3]);
    rts.cpu = argc > 4 ? std::atoi(argv[4]) : -1;
    if (const auto r = cacc::rt::apply_realtime(rts); !r) {
      std::printf("error: %s\n", r.message().c_str());
      return 1;
    }
    std::printf("realtime: SCHED_FIFO priority %d, cpu %d, memory locked\n", rts.priority, rts.cpu);
  }

  std::array<double, J> tau{};
  timespec next{};
  clock_gettime(CLOCK_MONOTONIC, &next);
  double worst_us = 0;
  long misses = 0, collision_at = -1, early_collisions = 0;
  int state = 0;
  unsigned seed = 1;
  for (long t = 0; t < ticks; ++t) {
    next.tv_nsec += period_ms * 1'000'000;
    if (next.tv_nsec >= 1'000'000'000) next.tv_nsec -= 1'000'000'000, ++next.tv_sec;
    clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &next, nullptr);
    timespec a{}, b{};
    clock_gettime(CLOCK_MONOTONIC, &a);
    const long ms = t * period_ms;
    for (int j = 0; j < J; ++j) {
      seed = seed * 1103515245u + 12345u;
      const double noise = 0.02 * (double(seed >> 8 & 0xffff) / 65536.0 - 0.5);
      const double wipe =
          ms >= 1000 && ms < 1800 ? 1.5 * (1 + 0.1 * std::sin(0.3 * double(ms))) : 0;
      const double impact =
          ms >= 2000 && ms < 2030 ? 12 * std::sin(3.14159 * double(ms - 2000) / 30) : 0;
      tau[std::size_t(j)] = noise + (j == 1 || j == 3 ? wipe + impact : 0.2 * impact);
    }
    const auto r = clf->push(tau);
    clock_gettime(CLOCK_MONOTONIC, &b);
    const double us = double(b.tv_sec - a.tv_sec) * 1e6 + double(b.tv_nsec - a.tv_nsec) / 1e3;
    worst_us = std::max(worst_us, us);
    misses += us > 1000.0 * double(period_ms);
    if (r.state != state) {
      // A sensor fault (a NaN or Inf torque in a window) is a state of its own, no class: a
      // controller would stop or fall back here.
      auto name = [](int s) { return model::state_name(s); };
      std::printf("tick %ld: %s -> %s\n", t, name(state), name(r.state));
      early_collisions += r.state == 2 && t < impact_at;
      state = r.state;
    }
    if (collision_at < 0 && state == 2 && t >= impact_at) collision_at = t;
  }
  // Collision states before the impact are false alarms (the wipe is an intended contact); they
  // are reported, not failed on: telling the two apart is the model's job, not the loop's.
  std::printf("ticks=%ld max_tick_us=%.1f deadline_misses=%ld collision_detected_at=%ld "
              "collisions_before_impact=%ld\n",
              ticks, worst_us, misses, collision_at, early_collisions);
  int rc = 0;
  const long within_ms = period_ms == 1 ? 100 : 200;
  if (ticks > impact_at &&
      (collision_at < 0 || (collision_at - impact_at) * period_ms > within_ms)) {
    std::printf("error: the impact at tick %ld was not reported as a Collision within %ld ms\n",
                impact_at, within_ms);
    rc = 1;
  }
  if (worst_us > max_tick_us) {
    std::printf("error: the slowest tick took %.1f us (allowed: %.1f)\n", worst_us, max_tick_us);
    rc = 1;
  }
  return rc;
}
