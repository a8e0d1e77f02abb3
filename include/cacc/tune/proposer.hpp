#pragma once
/// \file
/// What to try next: the search strategies of cacc-tune behind one interface (docs/tuning.md,
/// "Trials"). A proposer sees the trials so far (their records, in the order they were added)
/// and how many the scheduler can take, and answers with configurations and budgets; it never
/// runs anything, so it is tested without processes (tests/test_tune.cpp).
///   random     --max-trials distinct configurations, drawn uniformly
///   bayesian   --initial-points random ones, then the maximum of an acquisition under a
///              Gaussian process (gp.hpp) of the completed trials, the open ones standing in with
///              the worst objective seen (a "constant liar")
///   hyperband  the brackets and rounds of hyperband.hpp: a round's best half (1 / factor) goes on
///              from its checkpoint with more epochs
///   fixed      one trial of the space's defaults (the thesis's `--train none`)
/// A configuration at least as large in every shape parameter as one rejected for its latency is
/// never proposed (more filters or units never run faster).
/// A proposer holds its Space by reference: the space must outlive it.
#include "cacc/core/random.hpp"
#include "cacc/tune/gp.hpp"
#include "cacc/tune/hyperband.hpp"
#include "cacc/tune/space.hpp"
#include "cacc/tune/trial.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace cacc::tune {

/// A trial to add: its configuration and budget (and Hyperband place).
struct Proposal {
  Config config;
  int epochs = 0;
  int bracket = -1, round = -1, parent = -1;
};

/// What the scheduler can take now.
struct Demand {
  int room = 1;   ///< trials it would add now (running ones plus a queue)
  int urgent = 1; ///< of them, how many it needs for anything to run: a proposer that would
                  ///< rather wait for results (Bayesian) proposes at least these
};

using Trials = std::vector<const TrialRecord*>;

class Proposer {
public:
  virtual ~Proposer() = default;
  /// The trials to add now; none: wait for results, or the search is over when nothing runs.
  virtual std::vector<Proposal> propose(const Trials& trials, Demand demand) = 0;
};

/// Drawing configurations not tried yet: what every strategy shares.
class Drawer {
public:
  Drawer(const Space& space, std::uint64_t seed) : space_(space), rng_(seed) {}
  const Space& space() const noexcept { return space_; }

  /// Tried already (in this Hyperband bracket; -1: outside Hyperband), proposed in this round of
  /// proposals, or over the latency budget.
  bool tried(const Config& c, const Trials& trials, const std::vector<Proposal>& fresh,
             int bracket = -1) const {
    for (const auto* t : trials)
      if (t->config == c && t->bracket == bracket) return true;
    for (const auto& p : fresh)
      if (p.config == c && p.bracket == bracket) return true;
    return over_budget(space_.shape_of(c), trials);
  }
  /// At least as large in every shape parameter as a shape rejected for its latency.
  bool over_budget(const Config& shape, const Trials& trials) const {
    for (const auto* t : trials) {
      if (t->state != TrialState::rejected) continue;
      const Config r = space_.shape_of(t->config);
      bool bigger = true;
      for (const auto& [k, v] : r.items()) {
        const auto it = shape.find(k);
        bigger = bigger && it != shape.end() &&
                 (v.is_number() ? it->is_number() && it->get<double>() >= v.get<double>()
                                : *it == v); // a family: the same one
      }
      if (bigger) return true;
    }
    return false;
  }
  /// A configuration not tried, drawn uniformly; when nearly every one is, the first left.
  std::optional<Config> draw(const Trials& trials, const std::vector<Proposal>& fresh,
                             int bracket = -1) {
    for (int k = 0; k < 2000; ++k) {
      Config c = space_.at(std::size_t(rng_.uniform() * double(space_.size())));
      if (!tried(c, trials, fresh, bracket)) return c;
    }
    for (std::size_t k = 0; k < space_.size(); ++k)
      if (!tried(space_.at(k), trials, fresh, bracket)) return space_.at(k);
    return std::nullopt;
  }

private:
  const Space& space_;
  Rng rng_;
};

/// Trials that count towards --max-trials: every one not rejected.
inline int counted(const Trials& trials) {
  return int(std::count_if(trials.begin(), trials.end(),
                           [](const TrialRecord* t) { return t->state != TrialState::rejected; }));
}

class RandomProposer : public Proposer {
public:
  RandomProposer(const Space& space, int max_trials, int epochs, std::uint64_t seed)
      : draw_(space, seed), max_trials_(max_trials), epochs_(epochs) {}
  std::vector<Proposal> propose(const Trials& trials, Demand d) override {
    std::vector<Proposal> out;
    while (int(out.size()) < d.room && counted(trials) + int(out.size()) < max_trials_) {
      auto c = draw_.draw(trials, out);
      if (!c) break; // the space is exhausted
      out.push_back({std::move(*c), epochs_});
    }
    return out;
  }

private:
  Drawer draw_;
  int max_trials_, epochs_;
};

class BayesianProposer : public Proposer {
public:
  enum class Acquisition { expected_improvement, upper_confidence_bound };
  BayesianProposer(const Space& space, int max_trials, int epochs, int initial_points,
                   Acquisition a, std::uint64_t seed)
      : draw_(space, seed), max_trials_(max_trials), epochs_(epochs),
        initial_points_(initial_points), acquisition_(a), seed_(seed) {}

  std::vector<Proposal> propose(const Trials& trials, Demand d) override {
    std::vector<Proposal> out;
    while (int(out.size()) < d.room && counted(trials) + int(out.size()) < max_trials_) {
      std::optional<Config> c;
      if (counted(trials) + int(out.size()) >= initial_points_) {
        c = best_acquisition(trials, out);
        // too few results for a GP yet: wait for them, unless nothing else would run
        if (!c && int(out.size()) >= d.urgent) break;
      }
      if (!c) c = draw_.draw(trials, out);
      if (!c) break; // the space is exhausted
      out.push_back({std::move(*c), epochs_});
    }
    return out;
  }

  /// The untried configuration that maximises the acquisition (xi = 0.01 for expected
  /// improvement, kappa = 2 for the upper confidence bound) under a GP of the completed trials;
  /// open trials (and `fresh`) stand in with the worst objective seen. None with fewer than two
  /// results.
  std::optional<Config> best_acquisition(const Trials& trials,
                                         const std::vector<Proposal>& fresh) const {
    const Space& space = draw_.space();
    std::vector<std::vector<double>> xs;
    std::vector<double> ys;
    double worst = INFINITY, best = -INFINITY;
    for (const auto* t : trials)
      if (t->state == TrialState::completed)
        xs.push_back(space.encode(t->config)), ys.push_back(t->objective),
            worst = std::min(worst, t->objective), best = std::max(best, t->objective);
    if (xs.size() < 2) return std::nullopt;
    for (const auto* t : trials)
      if (t->state == TrialState::pending || t->state == TrialState::running)
        xs.push_back(space.encode(t->config)), ys.push_back(worst);
    for (const auto& p : fresh) xs.push_back(space.encode(p.config)), ys.push_back(worst);
    const FittedGp gp(xs, ys, seed_ + xs.size());
    std::optional<Config> arg;
    double top = -INFINITY;
    for (std::size_t k = 0; k < space.size(); ++k) {
      const Config c = space.at(k);
      if (draw_.tried(c, trials, fresh)) continue;
      const auto [mu, sd] = gp.predict(space.encode(c));
      const double a = acquisition_ == Acquisition::upper_confidence_bound
                           ? upper_confidence_bound(mu, sd, 2.0)
                           : expected_improvement(mu, sd, best, 0.01);
      if (a > top) top = a, arg = c;
    }
    return arg;
  }

private:
  Drawer draw_;
  int max_trials_, epochs_, initial_points_;
  Acquisition acquisition_;
  std::uint64_t seed_;
};

class HyperbandProposer : public Proposer {
public:
  HyperbandProposer(const Space& space, int max_epochs, int factor, std::uint64_t seed)
      : draw_(space, seed), schedule_(hyperband_schedule(max_epochs, factor)) {}
  const std::vector<HyperbandRound>& schedule() const noexcept { return schedule_; }

  /// A round's trials all at once when it starts (round 0: fresh configurations; later rounds:
  /// the previous round's best, each going on from its trial); nothing while a round runs.
  std::vector<Proposal> propose(const Trials& trials, Demand) override {
    while (at_ < schedule_.size()) {
      const HyperbandRound& r = schedule_[at_];
      if (!started_) {
        started_ = true;
        std::vector<Proposal> out;
        if (r.round == 0) {
          for (int k = 0; k < r.configs; ++k) {
            auto c = draw_.draw(trials, out, r.bracket);
            if (!c) break; // fewer configurations than the bracket wants
            out.push_back({std::move(*c), r.epochs, r.bracket, 0, -1});
          }
        } else {
          std::vector<const TrialRecord*> prev;
          for (const auto* t : trials)
            if (t->bracket == r.bracket && t->round == r.round - 1 &&
                t->state == TrialState::completed)
              prev.push_back(t);
          std::stable_sort(prev.begin(), prev.end(), [](const auto* a, const auto* b) {
            return a->objective > b->objective;
          });
          for (std::size_t k = 0; k < prev.size() && int(k) < r.configs; ++k)
            out.push_back({prev[k]->config, r.epochs, r.bracket, r.round, prev[k]->id});
        }
        if (!out.empty()) return out;
      }
      for (const auto* t : trials)
        if (t->bracket == r.bracket && t->round == r.round && !t->finished())
          return {}; // the round is still running
      ++at_, started_ = false;
    }
    return {};
  }

private:
  Drawer draw_;
  std::vector<HyperbandRound> schedule_;
  std::size_t at_ = 0;
  bool started_ = false;
};

/// One trial of the space's defaults.
class FixedProposer : public Proposer {
public:
  FixedProposer(const Space& space, int epochs) : space_(space), epochs_(epochs) {}
  std::vector<Proposal> propose(const Trials& trials, Demand) override {
    if (!trials.empty()) return {};
    return {{space_.defaults(), epochs_}};
  }

private:
  const Space& space_;
  int epochs_;
};

} // namespace cacc::tune
