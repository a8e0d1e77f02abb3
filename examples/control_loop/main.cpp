// A minimal control loop: every 1 ms (absolute deadlines), read 7 joint torques, push them into
// the streaming classifier, react to its debounced state. The torques here are synthetic (motion
// noise, a wiping contact from 1.0 s, an impact at 2.0 s); a robot reads its observer instead.
//   control_loop [ticks]
#include CACC_MODEL_HEADER

#include "cacc/realtime/stream.hpp"

#include <time.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <memory>

namespace model = cacc_model;

int main(int argc, char** argv) {
  const long ticks = argc > 1 ? std::atol(argv[1]) : 3000;
  using Classifier = cacc::rt::StreamingClassifier<model::Net, model::Representation, 7>;
  cacc::rt::StreamConfig cfg;
  cfg.preprocess = cacc::dsp::parse_preprocess(model::preprocess);
  auto clf = std::make_unique<Classifier>(model::weights(), cfg); // all allocation happens here

  std::array<double, 7> tau{};
  timespec next{};
  clock_gettime(CLOCK_MONOTONIC, &next);
  double worst_us = 0;
  int state = 0;
  unsigned seed = 1;
  for (long t = 0; t < ticks; ++t) {
    next.tv_nsec += 1'000'000;
    if (next.tv_nsec >= 1'000'000'000) next.tv_nsec -= 1'000'000'000, ++next.tv_sec;
    clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &next, nullptr);
    timespec a{}, b{};
    clock_gettime(CLOCK_MONOTONIC, &a);
    for (int j = 0; j < 7; ++j) {
      seed = seed * 1103515245u + 12345u;
      const double noise = 0.02 * (double(seed >> 8 & 0xffff) / 65536.0 - 0.5);
      const double wipe = t >= 1000 && t < 1800 ? 1.5 * (1 + 0.1 * std::sin(0.3 * double(t))) : 0;
      const double impact =
          t >= 2000 && t < 2030 ? 12 * std::sin(3.14159 * double(t - 2000) / 30) : 0;
      tau[std::size_t(j)] = noise + (j == 1 || j == 3 ? wipe + impact : 0.2 * impact);
    }
    const auto r = clf->push(tau);
    clock_gettime(CLOCK_MONOTONIC, &b);
    worst_us =
        std::max(worst_us, double(b.tv_sec - a.tv_sec) * 1e6 + double(b.tv_nsec - a.tv_nsec) / 1e3);
    if (r.state != state) {
      std::printf("tick %ld: %s -> %s\n", t, model::classes[state], model::classes[r.state]);
      state = r.state;
    }
  }
  std::printf("ticks=%ld max_tick_us=%.1f\n", ticks, worst_us);
  return 0;
}
