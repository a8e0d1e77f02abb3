#pragma once
/// \file
/// The robotics state of the art on torque logs: the momentum observer's residual r = tau_ext
/// against a threshold, and magnitude bands for contact against collision.
///  - constant threshold: |r_j| > c_j;
///  - time-varying threshold (Sotoudehnejad et al., 2012: the model error that the residual carries
///    grows with the motion): |r_j(t)| > c_j + a_j |qd_j(t)| + b_j |qdd_j(t)|, qdd by central
///    differences of the logged velocity.
/// A window is No Contact when its residual stays under the threshold; otherwise Collision when
/// the residual is large (|r| >= collision_nm) or rises fast (5 ms slope >= collision_rate), else
/// Contact. Every constant is fitted per joint on labelled training logs (fit()).
#include "cacc/core/error.hpp"
#include "cacc/core/torque_log.hpp"
#include "cacc/dsp/window_spec.hpp"

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

namespace cacc::baseline {

struct ObserverThreshold {
  struct Joint {
    double c = 0, a = 0, b = 0;                  ///< threshold c + a |qd| + b |qdd|, Nm
    double collision_nm = 0, collision_rate = 0; ///< bands: Nm and Nm/s
  };
  bool time_varying = false;
  std::vector<Joint> joints; ///< by column of the log

  static constexpr int slope_ms = 5;

  /// |qdd| of column col at sample i (central differences over +-5 samples), 0 without /qd.
  static double abs_qdd(const TorqueLog& log, std::size_t i, std::size_t col) {
    if (log.qd.empty()) return 0;
    const std::size_t J = log.joints(), lo = i >= 5 ? i - 5 : 0,
                      hi = std::min(i + 5, log.samples() - 1);
    if (hi == lo) return 0;
    const double dt = double(log.time_ms[hi] - log.time_ms[lo]) / 1000.0;
    return std::abs(log.qd[hi * J + col] - log.qd[lo * J + col]) / dt;
  }
  double threshold(const TorqueLog& log, std::size_t i, std::size_t col) const {
    const Joint& p = joints[col];
    if (!time_varying || log.qd.empty()) return p.c;
    return p.c + p.a * std::abs(log.qd[i * log.joints() + col]) + p.b * abs_qdd(log, i, col);
  }

  /// What the window for decision point ms (as the data pipeline's window_at) says, per the fitted
  /// rules.
  struct Features {
    bool exceeds = false;
    double peak = 0, rate = 0;
  };
  Features features(const TorqueLog& log, std::size_t col, std::int64_t ms,
                    const dsp::WindowSpec& spec = {}) const {
    const std::size_t first = log.index_at(ms - spec.lead_ms());
    const std::size_t last = std::min(first + std::size_t(spec.length), log.samples());
    Features f;
    for (std::size_t i = first; i < last; ++i) {
      const double r = std::abs(log.at(i, col));
      f.exceeds = f.exceeds || r > threshold(log, i, col);
      f.peak = std::max(f.peak, r);
      if (i >= first + slope_ms)
        f.rate = std::max(f.rate, std::abs(log.at(i, col) - log.at(i - slope_ms, col)) /
                                      (slope_ms / 1000.0));
    }
    return f;
  }
  int classify(const Features& f, std::size_t col) const {
    if (!f.exceeds) return 0;
    const Joint& p = joints[col];
    return f.peak >= p.collision_nm || f.rate >= p.collision_rate ? 2 : 1;
  }
  int classify(const TorqueLog& log, std::size_t col, std::int64_t ms,
               const dsp::WindowSpec& spec = {}) const {
    return classify(features(log, col, ms, spec), col);
  }

  /// Fits every joint on labelled logs (all with the same joints): the threshold so that 99.9 %
  /// of quiet windows stay under it (time-varying: its slopes by least squares of |r| on
  /// |qd| and |qdd| over those samples), then the bands that best separate Contact from
  /// Collision windows (balanced accuracy over windows every `stride` ms).
  static ObserverThreshold fit(const std::vector<TorqueLog>& logs, bool time_varying,
                               const dsp::WindowSpec& spec = {}, int stride = 10) {
    if (logs.empty()) throw Error("the observer baseline needs labelled training logs");
    ObserverThreshold m;
    m.time_varying = time_varying;
    const std::size_t J = logs.front().joints();
    for (const auto& l : logs) {
      if (l.label.empty()) throw Error("the observer baseline needs labelled logs (/label)");
      if (l.joints() != J) throw Error("the training logs have different joints");
      if (time_varying && l.qd.empty())
        throw Error("a time-varying threshold needs joint velocities (/qd) in every log");
    }
    m.joints.resize(J);
    for (std::size_t col = 0; col < J; ++col) {
      Joint& p = m.joints[col];
      if (time_varying) { // |r| ~ c + a |qd| + b |qdd| over quiet samples
        Eigen::Matrix3d A = Eigen::Matrix3d::Zero();
        Eigen::Vector3d rhs = Eigen::Vector3d::Zero();
        for (const auto& l : logs)
          for (std::size_t i = 0; i < l.samples(); i += 3) {
            if (l.label[i] != 0) continue;
            const Eigen::Vector3d x(1.0, std::abs(l.qd[i * J + col]), abs_qdd(l, i, col));
            A += x * x.transpose(), rhs += x * std::abs(l.at(i, col));
          }
        const Eigen::Vector3d w = A.ldlt().solve(rhs);
        p.a = std::max(w[1], 0.0), p.b = std::max(w[2], 0.0);
      }
      // c: 99.9 % of quiet windows (every sample No Contact) stay under the threshold, so the
      // peak of |r| - (a |qd| + b |qdd|) over a window, not over a sample, sets it.
      std::vector<double> excess;
      p.c = 0;
      for (const auto& l : logs) {
        const auto [lo, hi] = dsp::window_range(l.time_ms, spec);
        for (std::int64_t ms = lo; ms <= hi; ms += stride) {
          const std::size_t first = l.index_at(ms - spec.lead_ms());
          double e = -std::numeric_limits<double>::infinity();
          bool quiet = true;
          for (std::size_t i = first;
               i < first + std::size_t(spec.length) && i < l.samples() && quiet; ++i) {
            quiet = l.label[i] == 0;
            e = std::max(e, std::abs(l.at(i, col)) - m.threshold(l, i, col));
          }
          if (quiet) excess.push_back(e);
        }
      }
      if (excess.empty()) throw Error("the training logs have no No Contact windows");
      const std::size_t q = std::min(excess.size() - 1, std::size_t(0.999 * double(excess.size())));
      std::nth_element(excess.begin(), excess.begin() + std::ptrdiff_t(q), excess.end());
      p.c = excess[q];

      // Bands: over windows that exceed the threshold, the peak and rate cuts that best split
      // Contact from Collision.
      std::vector<std::pair<Features, int>> w;
      for (const auto& l : logs) {
        const auto [lo, hi] = dsp::window_range(l.time_ms, spec);
        for (std::int64_t ms = lo; ms <= hi; ms += stride) {
          const int y = l.label[l.index_at(ms)];
          if (y != 1 && y != 2) continue;
          const Features f = m.features(l, col, ms, spec);
          if (f.exceeds) w.push_back({f, y});
        }
      }
      // Candidate cuts: midway between neighbours of different class in each feature's order
      // (the only places a cut changes anything), at most 60 of them, and "never".
      auto cuts = [&](auto&& feature) {
        std::vector<std::pair<double, int>> v;
        for (const auto& [f, y] : w) v.push_back({feature(f), y});
        std::sort(v.begin(), v.end());
        std::vector<double> c;
        for (std::size_t k = 0; k + 1 < v.size(); ++k)
          if (v[k].second != v[k + 1].second && v[k].first < v[k + 1].first)
            c.push_back(0.5 * (v[k].first + v[k + 1].first));
        std::vector<double> out{std::numeric_limits<double>::infinity()};
        const std::size_t step = std::max<std::size_t>(1, c.size() / 60);
        for (std::size_t k = 0; k < c.size(); k += step) out.push_back(c[k]);
        return out;
      };
      const auto peak_cuts = cuts([](const Features& f) { return f.peak; });
      const auto rate_cuts = cuts([](const Features& f) { return f.rate; });
      double best = -1;
      p.collision_nm = p.collision_rate = std::numeric_limits<double>::infinity();
      for (double pc : peak_cuts)
        for (double rc : rate_cuts) {
          std::size_t ok[3] = {}, n[3] = {};
          for (const auto& [f, y] : w) {
            ++n[y];
            ok[y] += (f.peak >= pc || f.rate >= rc ? 2 : 1) == y;
          }
          const double bal = 0.5 * (n[1] ? double(ok[1]) / double(n[1]) : 1.0) +
                             0.5 * (n[2] ? double(ok[2]) / double(n[2]) : 1.0);
          if (bal > best) best = bal, p.collision_nm = pc, p.collision_rate = rc;
        }
    }
    return m;
  }
};

} // namespace cacc::baseline
