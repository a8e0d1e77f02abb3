#pragma once
/// \file
/// Joint trajectories as pieces: hold, minimum-jerk moves, and a smooth brake to standstill (the
/// robot's reaction to a detected collision). Evaluated forward in time.
#include "cacc/sim/arm.hpp"

#include <vector>

namespace cacc::sim {

struct State {
  Joints q{}, qd{}, qdd{};
};

struct Piece {
  enum Kind { hold, min_jerk, brake } kind = hold;
  double t0 = 0, duration = 0;
  Joints q0{}, q1{}, v0{}; ///< min_jerk: q0 -> q1; brake: from q0 at velocity v0; hold: q0
};

class Trajectory {
public:
  double end() const { return pieces_.empty() ? 0.0 : pieces_.back().t0 + pieces_.back().duration; }
  Joints last() const { return pieces_.empty() ? Joints{} : at(end()).q; }

  void hold(const Joints& q, double duration) { push({Piece::hold, end(), duration, q, q, {}}); }
  void move(const Joints& to, double duration) {
    push({Piece::min_jerk, end(), duration, last(), to, {}});
  }
  /// Cuts the trajectory at t and brakes to standstill within `duration` (then holds `rest`).
  void brake_at(double t, double duration, double rest) {
    const State s = at(t);
    while (!pieces_.empty() && pieces_.back().t0 >= t) pieces_.pop_back();
    if (!pieces_.empty()) pieces_.back().duration = t - pieces_.back().t0;
    push({Piece::brake, t, duration, s.q, s.q, s.qd});
    hold(at(end()).q, rest);
  }

  State at(double t) const {
    State s;
    if (pieces_.empty()) return s;
    const Piece* p = &pieces_.back();
    for (const auto& c : pieces_)
      if (t < c.t0 + c.duration) {
        p = &c;
        break;
      }
    const double T = p->duration > 0 ? p->duration : 1.0;
    const double tau = std::clamp((t - p->t0) / T, 0.0, 1.0);
    for (int k = 0; k < dof; ++k) {
      const std::size_t j = std::size_t(k);
      switch (p->kind) {
      case Piece::hold:
        s.q[j] = p->q0[j];
        break;
      case Piece::min_jerk: {
        const double d = p->q1[j] - p->q0[j];
        const double x = tau * tau * tau * (10 - 15 * tau + 6 * tau * tau);
        const double v = 30 * tau * tau * (1 - tau) * (1 - tau) / T;
        const double a = 60 * tau * (1 - tau) * (1 - 2 * tau) / (T * T);
        s.q[j] = p->q0[j] + d * x, s.qd[j] = d * v, s.qdd[j] = d * a;
        break;
      }
      case Piece::brake: {
        // velocity v0 (1 - x(tau)) with x the minimum-jerk profile: smooth to standstill.
        const double X = tau * tau * tau * tau * (2.5 - 3 * tau + tau * tau); // integral of x
        const double x = tau * tau * tau * (10 - 15 * tau + 6 * tau * tau);
        const double xd = 30 * tau * tau * (1 - tau) * (1 - tau) / T;
        s.q[j] = p->q0[j] + p->v0[j] * T * (tau - X);
        s.qd[j] = p->v0[j] * (1 - x);
        s.qdd[j] = -p->v0[j] * xd;
        break;
      }
      }
    }
    return s;
  }

private:
  void push(const Piece& p) {
    if (p.duration > 0) pieces_.push_back(p);
  }
  std::vector<Piece> pieces_;
};

} // namespace cacc::sim
