#pragma once
/// \file
/// Splits that do not leak. Consecutive windows overlap by 99 ms, so a random split puts nearly
/// the same image on both sides. Windows are grouped into runs (same joint, recording and class,
/// consecutive milliseconds) and whole runs go to one side: grouped k-fold (stratified by class),
/// leave-one-joint-out, and a grouped hold-out. The thesis's random folds exist for comparison.
#include "cacc/core/error.hpp"
#include "cacc/data/thesis_dataset.hpp"

#include <algorithm>
#include <cstdint>
#include <map>
#include <numeric>
#include <random>
#include <tuple>
#include <utility>
#include <vector>

namespace cacc::data {

/// Run id of every sample (0..runs-1). A window whose name has no joint and millisecond is a run
/// of its own.
inline std::vector<int> run_ids(const Dataset& d, std::int64_t max_gap_ms = 1) {
  std::vector<std::size_t> order(d.samples.size());
  std::iota(order.begin(), order.end(), 0);
  auto key = [&](std::size_t i) {
    const auto& s = d.samples[i];
    return std::tuple(s.window.joint, s.window.recording, s.class_id, s.window.ms);
  };
  std::sort(order.begin(), order.end(), [&](auto a, auto b) { return key(a) < key(b); });
  std::vector<int> run(d.samples.size(), -1);
  int next = -1;
  for (std::size_t k = 0; k < order.size(); ++k) {
    const auto& s = d.samples[order[k]];
    bool same = false;
    if (k > 0 && s.window.joint >= 0) {
      const auto& p = d.samples[order[k - 1]];
      same = p.window.joint == s.window.joint && p.window.recording == s.window.recording &&
             p.class_id == s.class_id && s.window.ms - p.window.ms <= max_gap_ms;
    }
    run[order[k]] = same ? next : ++next;
  }
  return run;
}

/// fold[i] in [0, k): whole runs per fold, each class's runs spread over the folds so that every
/// fold gets about 1/k of every class (largest runs first, each to the fold with the fewest
/// samples of that class). Deterministic for a seed (ties broken by a seeded shuffle).
inline std::vector<int> grouped_folds(const Dataset& d, int k, unsigned seed = 1) {
  if (k < 2) throw Error("k-fold needs k >= 2");
  const auto run = run_ids(d);
  const int runs = run.empty() ? 0 : *std::max_element(run.begin(), run.end()) + 1;
  std::vector<std::size_t> size(std::size_t(runs), 0);
  std::vector<int> cls(std::size_t(runs), 0);
  for (std::size_t i = 0; i < run.size(); ++i)
    ++size[std::size_t(run[i])], cls[std::size_t(run[i])] = d.samples[i].class_id;
  std::vector<int> order(static_cast<std::size_t>(runs));
  std::iota(order.begin(), order.end(), 0);
  std::mt19937 g(seed);
  std::shuffle(order.begin(), order.end(), g);
  std::stable_sort(order.begin(), order.end(),
                   [&](int a, int b) { return size[std::size_t(a)] > size[std::size_t(b)]; });
  std::vector<std::vector<std::size_t>> load(d.class_names.size(),
                                             std::vector<std::size_t>(std::size_t(k), 0));
  std::vector<int> fold_of_run(std::size_t(runs), 0);
  for (int r : order) {
    auto& l = load[std::size_t(cls[std::size_t(r)])];
    const int f = int(std::min_element(l.begin(), l.end()) - l.begin());
    fold_of_run[std::size_t(r)] = f;
    l[std::size_t(f)] += size[std::size_t(r)];
  }
  std::vector<int> fold(run.size());
  for (std::size_t i = 0; i < run.size(); ++i) fold[i] = fold_of_run[std::size_t(run[i])];
  return fold;
}

/// Grouped, class-stratified k-fold for any grouping (a dataset's /group column): fold[i] for
/// every sample, whole groups per fold, balanced per class by the group's majority label.
inline std::vector<int> folds_of_groups(const std::vector<std::int64_t>& group,
                                        const std::vector<std::uint8_t>& label, std::size_t classes,
                                        int k, unsigned seed = 1) {
  if (k < 2) throw Error("k-fold needs k >= 2");
  std::map<std::int64_t, std::vector<std::size_t>> members;
  for (std::size_t i = 0; i < group.size(); ++i) members[group[i]].push_back(i);
  std::vector<std::pair<std::size_t, int>> units; // (size, majority class)
  std::vector<std::int64_t> ids;
  for (const auto& [g, idx] : members) {
    std::vector<std::size_t> c(classes, 0);
    for (auto i : idx) ++c[label[i]];
    // A group is placed by its rarest class present: collisions are what the folds must share.
    int cls = 0;
    for (std::size_t q = 0; q < classes; ++q)
      if (c[q]) cls = int(q);
    units.push_back({idx.size(), cls});
    ids.push_back(g);
  }
  std::vector<std::size_t> order(units.size());
  std::iota(order.begin(), order.end(), 0);
  std::mt19937 gen(seed);
  std::shuffle(order.begin(), order.end(), gen);
  std::stable_sort(order.begin(), order.end(),
                   [&](auto a, auto b) { return units[a].first > units[b].first; });
  std::vector<std::vector<std::size_t>> load(classes, std::vector<std::size_t>(std::size_t(k), 0));
  std::vector<int> fold(group.size(), 0);
  for (auto u : order) {
    auto& l = load[std::size_t(units[u].second)];
    const int f = int(std::min_element(l.begin(), l.end()) - l.begin());
    l[std::size_t(f)] += units[u].first;
    for (auto i : members[ids[u]]) fold[i] = f;
  }
  return fold;
}

/// The thesis's way (for comparison only: it leaks): samples shuffled into k folds.
inline std::vector<int> random_folds(std::size_t n, int k, unsigned seed = 1) {
  if (k < 2 || std::size_t(k) > n)
    throw Error("random k-fold with k = " + std::to_string(k) +
                " needs 2 <= k <= " + std::to_string(n) + " samples");
  std::vector<int> fold(n);
  for (std::size_t i = 0; i < n; ++i) fold[i] = int(i % std::size_t(k));
  std::mt19937 g(seed);
  std::shuffle(fold.begin(), fold.end(), g);
  return fold;
}

/// One fold per distinct key: fold[i] = index of key[i] in the sorted distinct keys (which go to
/// `keys` if given).
template <class K>
std::vector<int> folds_by_key(const std::vector<K>& key, std::vector<K>* keys = nullptr) {
  std::vector<K> ks = key;
  std::sort(ks.begin(), ks.end());
  ks.erase(std::unique(ks.begin(), ks.end()), ks.end());
  std::vector<int> fold;
  fold.reserve(key.size());
  for (const K& k : key)
    fold.push_back(int(std::lower_bound(ks.begin(), ks.end(), k) - ks.begin()));
  if (keys) *keys = std::move(ks);
  return fold;
}

/// Leave-pair-out: one fold per (joint, class) pair present (sorted by joint, then class). A fold's
/// model never sees that class on that joint, though it sees the class on other joints and the
/// joint in other classes: the shift between the thesis's Train set and its withheld recordings,
/// where most windows show a class on a joint Train never has it on.
inline std::vector<int> pair_folds(const std::vector<int>& joint,
                                   const std::vector<std::uint8_t>& y,
                                   std::vector<std::pair<int, int>>* pairs = nullptr) {
  if (joint.size() != y.size()) throw Error("pair_folds: joints and labels differ in number");
  std::vector<std::pair<int, int>> key;
  key.reserve(y.size());
  for (std::size_t i = 0; i < y.size(); ++i) key.emplace_back(joint[i], int(y[i]));
  return folds_by_key(key, pairs);
}

/// Leave-one-run-out: one fold per group (a run of a joint's consecutive windows, or a log's
/// time block), sorted by group id.
inline std::vector<int> group_folds(const std::vector<std::int64_t>& group,
                                    std::vector<std::int64_t>* groups = nullptr) {
  return folds_by_key(group, groups);
}

/// fold[i] = index of joint[i] in the sorted list of joints (one fold per joint), which goes to
/// `joints` if given.
inline std::vector<int> joint_folds(const std::vector<int>& joint,
                                    std::vector<int>* joints = nullptr) {
  return folds_by_key(joint, joints);
}
inline std::vector<int> joint_folds(const Dataset& d, std::vector<int>* joints = nullptr) {
  std::vector<int> joint;
  for (const auto& s : d.samples) joint.push_back(s.window.joint);
  return joint_folds(joint, joints);
}

} // namespace cacc::data
