#pragma once
/// \file
/// A streaming contact classifier for a control loop: push() the J joint torques once per tick
/// (1 kHz, or the rate the model was trained at: a window is StreamConfig::window samples, 100 at
/// 1 kHz, 50 at 500 Hz). Inside: a ring buffer per joint, the window -> tensor path of the data
/// pipeline (FFTW plans made in the constructor, executed on member buffers), the compiled network,
/// and a scheduler that classifies PerTick joints per tick, round robin (PerTick = 1: each of 7
/// joints every 7 ms, what ThesisNet's 0.4 ms allow; PerTick = J: every joint every tick, what a
/// profile network's microseconds allow), plus a debounced arm state. A whole-arm representation
/// (one window holds all J joints: dsp::repr::ProfileArm<J>) is classified once every tick, one
/// class for the arm.
///
/// Real-time contract: push() is noexcept, allocates nothing, takes no lock, and does the same
/// work every tick (at most PerTick windows and forward passes); everything is allocated in the
/// constructor.
///
/// The window of a tick t is the last `window` samples, [t - window + 1, t]; a model trained on
/// windows whose decision point is `lead` samples after their start (cacc-dataset --lead, in ms)
/// classifies the state of tick t - window + 1 + lead (1 kHz, lead 90: ten ticks ago).
///
/// Non-finite samples (a sensor fault): the joint's last finite value is held in its buffer (a
/// leading run holds 0), the joint is flagged faulty for as long as a held value is inside its
/// window, and the fault count grows. A stuck sensor (the same value bit for bit on
/// StreamConfig::stuck_ticks consecutive ticks, e.g. all zeros) is flagged the same way, from the
/// tick it is called stuck until a window after it changes. While any joint is faulty the arm state
/// reported is rt::fault_state (255), never a class: the classification of held values is no
/// measurement. Inference and debouncing go on over the held values, so the state returns as soon
/// as the windows are clean again.
///
/// A window is called Collision when that is its likeliest class and, if `collision_probability`
/// is set, its Collision probability reaches it.
///
/// Debouncing: rt::Debouncer (debounce.hpp), fed with each classification.
#include "cacc/core/network.hpp"
#include "cacc/dsp/preprocess.hpp"
#include "cacc/dsp/representation.hpp"
#include "cacc/eval/detection.hpp"
#include "cacc/realtime/debounce.hpp"
#include "cacc/realtime/operating_point.hpp"
#include "cacc/realtime/recipe.hpp"

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <cstdint>
#include <map>
#include <memory>
#include <span>
#include <string>
#include <type_traits>
#include <vector>

namespace cacc::rt {

using eval::fault_state; ///< the arm state of a tick with a sensor fault in its window

/// The debouncing (confirm, hold_ticks: DebounceConfig) and what the windows need.
struct StreamConfig : DebounceConfig {
  dsp::PreprocessParams preprocess{};
  /// Samples a window holds: 100 ms of the model's rate (100 at 1 kHz, 50 at 500 Hz), at most
  /// StreamingClassifier::buffer.
  int window = 100;
  /// A window is a Collision only when its Collision probability reaches this (else the likelier
  /// of the others): a model trained on balanced classes sees collisions far more often than a
  /// robot does, and this undoes that prior. 0: plain argmax.
  float collision_probability = 0;
  /// A joint whose torque repeats the same value bit for bit on this many consecutive ticks is a
  /// stuck sensor (an all-zero one included): a fault, as a non-finite sample is, until it
  /// changes and a window has passed. 0: never. The default is 30 s at the rate stream_config
  /// sets (30 000 ticks at 1 kHz): the real Doosan logs hold one value for up to 11 s at rest.
  std::int64_t stuck_ticks = 30'000;
  /// The joints the arm has, 1 to the classifier's J (0: J): a one-joint network's loop compiled
  /// for J joints runs an arm of fewer (a 6-joint arm in the apps' 7-joint loop), each tick
  /// reading the first `joints` values. A whole-arm window takes exactly J.
  int joints = 0;
};

/// The default time a sensor may repeat itself before it is called stuck (StreamConfig).
inline constexpr std::int64_t default_stuck_ms = 30'000;

/// Puts operating point `p` into `c`: its debouncing for ticks `period_ms` apart (the hold in
/// ms turned into ticks) and its Collision probability.
inline void set_operating_point(StreamConfig& c, const OperatingPoint& p, int period_ms = 1) {
  static_cast<DebounceConfig&>(c) = debounce_config(p, period_ms);
  c.collision_probability = p.collision_probability;
}

/// The loop's configuration for a model's recipe: its preprocessing, its window's length and rate
/// and the operating point it records (the defaults where it records none).
inline StreamConfig stream_config(const ModelRecipe& r) {
  StreamConfig c;
  c.preprocess = r.preprocess;
  c.window = r.window.length;
  c.stuck_ticks = default_stuck_ms / r.window.period_ms;
  if (r.operating_point) set_operating_point(c, *r.operating_point, r.window.period_ms);
  return c;
}

template <class Seq, class Repr = dsp::repr::Thesis, int J = 7, int PerTick = 1,
          class Backend = DefaultBackend>
class StreamingClassifier {
public:
  static constexpr int joints = J, per_tick = PerTick,
                       buffer = 128; // a power of two: the longest window
  static constexpr std::size_t classes = Seq::output_shape::size;
  using Tensor = dsp::window_tensor_t<Repr>;
  /// One window of all J joints, classified every tick (else one joint a window, PerTick a tick).
  static constexpr bool whole_arm = Repr::joints > 1;
  static_assert(Repr::joints == 1 || Repr::joints == J,
                "cacc: a window holds one joint or all J joints");
  static_assert(!whole_arm || PerTick == 1, "cacc: a whole-arm window is classified once a tick");
  static_assert(Tensor::elems == Seq::input_shape::size,
                "cacc: the representation's tensor is not the network's input shape");
  static_assert(PerTick >= 1 && PerTick <= J, "cacc: classify 1 to J joints per tick");
  static_assert(classes >= 2, "cacc: the classes are No Contact, Contact, Collision[, ...] or "
                              "No Contact, Collision");

  struct Tick {
    int classified_joint = -1; ///< the (first) joint classified on this tick, -1: none (warming up)
    int classified = 0; ///< joints classified on this tick: classified_joint and the next (whole
                        ///< arm: 0 and J, all of them in one window)
    /// Debounced arm state (class id; 3 and above count as Collision), or fault_state while a
    /// sensor fault is inside some joint's window: a held non-finite sample, or a value a stuck
    /// sensor repeated (StreamConfig::stuck_ticks).
    int state = 0;
    bool fault = false; ///< a sensor fault (non-finite, or stuck) is inside some joint's window
  };

  StreamingClassifier(const Weights& w, StreamConfig c = {})
      : StreamingClassifier(std::span<const Weights>(&w, 1), c) {}

  /// An ensemble: each window goes through every member and the class probabilities are their
  /// mean (a tick costs a forward pass per member).
  StreamingClassifier(std::span<const Weights> members, StreamConfig c)
      : cfg_(c), debounce_(c), tensor_(make_tensor(c.preprocess)), window_(c.window),
        active_(c.joints ? c.joints : J), per_tick_(std::min(PerTick, active_)) {
    if (members.empty()) throw Error("a streaming classifier needs at least one network");
    if (window_ < 2 || window_ > buffer)
      throw Error("a streaming classifier's window is 2 to " + std::to_string(buffer) +
                  " samples, not " + std::to_string(window_));
    if (active_ < 1 || active_ > J || (whole_arm && active_ != J))
      throw Error("a streaming classifier " +
                  std::string(whole_arm ? "of a whole-arm window takes " + std::to_string(J)
                                        : "compiled for " + std::to_string(J) +
                                              " joints takes 1 to " + std::to_string(J)) +
                  " joints, not " + std::to_string(active_));
    for (const auto& w : members) nets_.push_back(make_network<Seq, Backend>(w));
    for (auto& b : ring_) b.fill(0.0);
    for (auto& p : probs_) p.fill(0.0f);
    last_.fill(0.0);
  }

  /// One tick: the arm's joint torques (the first active_joints() values; the rest are not read).
  Tick push(std::span<const double, J> tau) noexcept {
    const std::size_t slot = std::size_t(ticks_ & (buffer - 1));
    for (int j = 0; j < active_; ++j) {
      double v = tau[std::size_t(j)];
      if (!std::isfinite(v)) {
        v = last_[std::size_t(j)];
        ++faults_;
        held_until_[std::size_t(j)] = ticks_ + window_;
      } else {
        // (bit for bit: -0.0 and 0.0 differ, as two readings of a live sensor would)
        same_[std::size_t(j)] =
            ticks_ > 0 && std::bit_cast<std::uint64_t>(v) ==
                              std::bit_cast<std::uint64_t>(last_[std::size_t(j)])
                ? same_[std::size_t(j)] + 1
                : 0;
        if (cfg_.stuck_ticks > 0 && same_[std::size_t(j)] + 1 >= cfg_.stuck_ticks) {
          ++faults_;
          held_until_[std::size_t(j)] = ticks_ + window_;
        }
        last_[std::size_t(j)] = v;
      }
      ring_[std::size_t(j)][slot] = v;
    }
    Tick out;
    if (ticks_ + 1 >= window_ && whole_arm) {
      out.classified_joint = 0, out.classified = J;
      classify(0, slot);
    } else if (ticks_ + 1 >= window_) {
      out.classified_joint = next_, out.classified = per_tick_;
      for (int k = 0; k < per_tick_; ++k) {
        classify(next_, slot);
        next_ = next_ + 1 == active_ ? 0 : next_ + 1;
      }
    }
    out.state = debounce_.update(ticks_);
    for (int j = 0; j < active_; ++j) out.fault = out.fault || held_until_[std::size_t(j)] > ticks_;
    if (out.fault) out.state = fault_state;
    fault_ = out.fault;
    ++ticks_;
    return out;
  }

  /// The arm state of the last tick: as Tick::state (fault_state while a sensor fault is in a
  /// window).
  int state() const noexcept { return fault_ ? int(fault_state) : debounce_.state(); }
  /// The latest probabilities of joint j (zeros before its first classification; whole arm: the
  /// arm's, for every j).
  std::span<const float, classes> probabilities(int j) const noexcept {
    return probs_[std::size_t(j)];
  }
  /// The latest class of joint j.
  int joint_class(int j) const noexcept { return cls_[std::size_t(j)]; }
  std::int64_t ticks() const noexcept { return ticks_; }
  /// Faulty samples so far: non-finite ones, and those of a sensor called stuck.
  std::int64_t faults() const noexcept { return faults_; }
  int window() const noexcept { return window_; } ///< samples a window holds
  /// The joints a tick reads (StreamConfig::joints; J when it gives none).
  int active_joints() const noexcept { return active_; }

private:
  static std::unique_ptr<Tensor> make_tensor(const dsp::PreprocessParams& p) {
    if constexpr (std::is_constructible_v<Tensor, dsp::PreprocessParams>)
      return std::make_unique<Tensor>(p);
    else
      return std::make_unique<Tensor>();
  }

  /// Classifies joint j (whole arm: all joints, j = 0) on its last `window_` samples.
  void classify(int j, std::size_t newest) noexcept {
    const int n = window_;
    for (int w = 0; w < Repr::joints; ++w) { // oldest sample first, joint-major
      const auto& b = ring_[std::size_t(j + w)];
      for (int k = 0; k < n; ++k)
        win_[std::size_t(w * n + k)] = b[(newest + buffer - std::size_t(n - 1 - k)) & (buffer - 1)];
    }
    tensor_->compute(std::span<const double>(win_.data(), std::size_t(n) * Repr::joints),
                     x_.data());
    auto& p = probs_[std::size_t(j)];
    const std::span<const float, Seq::input_shape::size> x(x_);
    nets_[0]->forward(x, p);
    if (nets_.size() > 1) {
      for (std::size_t m = 1; m < nets_.size(); ++m) {
        nets_[m]->forward(x, member_);
        for (std::size_t c = 0; c < classes; ++c) p[c] += member_[c];
      }
      const float inv = 1.0f / float(nets_.size());
      for (auto& v : p) v *= inv;
    }
    const int c = window_class(p, cfg_.collision_probability);
    cls_[std::size_t(j)] = c;
    if constexpr (whole_arm)
      for (int o = 1; o < J; ++o) probs_[std::size_t(o)] = p, cls_[std::size_t(o)] = c;
    debounce_.classified(j, c, ticks_);
  }

  StreamConfig cfg_;
  Debouncer<J> debounce_;
  std::vector<std::unique_ptr<Network<Seq, Backend>>> nets_; ///< one, or an ensemble's members
  std::unique_ptr<Tensor> tensor_;
  std::array<std::array<double, buffer>, J> ring_{};
  std::array<double, J> last_{};
  std::array<std::int64_t, J> held_until_{};
  std::array<std::int64_t, J> same_{}; ///< ticks a joint's value repeated the previous one
  int window_;
  int active_, per_tick_; ///< joints a tick reads; windows a tick classifies (at most active_)
  std::array<double, std::size_t(buffer) * Repr::joints> win_{};
  std::array<float, Seq::input_shape::size> x_{};
  std::array<std::array<float, classes>, J> probs_{};
  std::array<float, classes> member_{}; ///< one ensemble member's probabilities
  std::array<int, J> cls_{};
  std::int64_t ticks_ = 0, faults_ = 0;
  bool fault_ = false;
  int next_ = 0;
};

} // namespace cacc::rt
