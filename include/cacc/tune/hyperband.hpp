#pragma once
/// \file
/// Hyperband's schedule (Li, Jamieson, DeSalvo, Rostamizadeh, Talwalkar, JMLR 18(185), 2018,
/// Algorithm 1): for maximum resource R (epochs) and halving rate eta, s_max = floor(log_eta R),
/// B = (s_max + 1) R; bracket s = s_max .. 0 starts n = ceil(B / R * eta^s / (s + 1))
/// configurations with r = R eta^-s epochs each; round i of it keeps n_i = floor(n eta^-i) of them
/// for r_i = r eta^i epochs (successive halving keeps the best floor(n_i / eta)).
#include "cacc/core/error.hpp"

#include <cmath>
#include <vector>

namespace cacc::tune {

struct HyperbandRound {
  int bracket = 0, round = 0, configs = 0, epochs = 0;
};

/// Rounds in the order Hyperband runs them, bracket by bracket (s = s_max first). Epochs are
/// rounded to the nearest whole epoch (exact when R is a power of eta).
inline std::vector<HyperbandRound> hyperband_schedule(int R, int eta) {
  if (R < 1) throw Error("hyperband: --max-epochs must be at least 1");
  if (eta < 2) throw Error("hyperband: --factor must be at least 2");
  int s_max = 0; // floor(log_eta R), in integers: the largest s with eta^s <= R
  for (long p = eta; p <= R; p *= eta) ++s_max;
  const double B = double(s_max + 1) * R;
  std::vector<HyperbandRound> out;
  for (int s = s_max; s >= 0; --s) {
    const double eta_s = std::pow(double(eta), s);
    // n = ceil(B / R * eta^s / (s + 1)); the small slack keeps exact integers exact
    const int n = int(std::ceil(B / R * eta_s / (s + 1) - 1e-9));
    const double r = R / eta_s;
    for (int i = 0; i <= s; ++i) {
      const int n_i = int(std::floor(n / std::pow(double(eta), i) + 1e-9));
      const int r_i = std::max(1, int(std::lround(r * std::pow(double(eta), i))));
      out.push_back({s, i, n_i, r_i});
    }
  }
  return out;
}

} // namespace cacc::tune
