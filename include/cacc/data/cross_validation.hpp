#pragma once
/// \file
/// Cross-validation as `cacc-train --kfold K --cv ...` runs it (docs/models.md, "Validation that
/// can see a shift"): a scheme says which fold each sample is in (data/split.hpp), and
/// cross_validate() trains one model per fold on the rest and scores the fold. Each fold's model
/// early-stops on a grouped part of its own training windows, never on the fold it is scored on:
/// selecting the epoch on the scored windows would score the best of many models (a fold of one
/// class scores 1.0 as soon as one epoch calls everything that class). Training is a callback,
/// so any network (or a test's stand-in) runs through the same protocol.
#include "cacc/core/error.hpp"
#include "cacc/data/split.hpp"

#include <cmath>
#include <cstdint>
#include <functional>
#include <set>
#include <string>
#include <vector>

namespace cacc::data {

/// One way of cutting the data into folds.
struct CvScheme {
  std::string key;                ///< the result file's name for it: kfold, leave_pair_out, ...
  std::string title;              ///< what the summary line calls it: "leave-pair-out (14 pairs)"
  std::string unit;               ///< what a fold holds, for its run names: fold, joint, pair, run
  std::vector<int> folds;         ///< per sample
  std::vector<std::string> names; ///< per fold: " (joint 3)", or "" (one entry per fold)
};

/// What the samples carry that the schemes cut by.
struct CvSamples {
  const std::vector<std::uint8_t>& y;
  const std::vector<std::int64_t>& group; ///< runs (thesis data) or log time blocks
  const std::vector<int>& joint;          ///< -1: unknown
  const std::vector<std::string>& classes;
  std::string source; ///< the dataset, for errors
};

/// Grouped (class-stratified, whole groups per fold) or random k-fold.
inline CvScheme kfold_scheme(const CvSamples& s, int k, bool random, unsigned seed) {
  // More folds than groups would leave folds empty, and an empty fold scores 0.
  const std::size_t units =
      random ? s.y.size() : std::set<std::int64_t>(s.group.begin(), s.group.end()).size();
  if (units < std::size_t(k))
    throw Error("--kfold " + std::to_string(k) + ": the data has only " + std::to_string(units) +
                (random ? " windows" : " groups (runs or log blocks)"));
  CvScheme c{"kfold",
             "kfold " + std::to_string(k) + " (" + (random ? "random" : "grouped") + " folds)",
             "fold",
             random ? random_folds(s.y.size(), k, seed)
                    : folds_of_groups(s.group, s.y, s.classes.size(), k, seed),
             std::vector<std::string>(std::size_t(k))};
  // Grouped folds spread each class's groups over the folds apart, so with few groups a fold can
  // stay empty (and would score NaN).
  const std::set<int> filled(c.folds.begin(), c.folds.end());
  if (filled.size() < std::size_t(k))
    throw Error("--kfold " + std::to_string(k) + ": the data's " + std::to_string(units) +
                " groups (runs or log blocks) fill only " + std::to_string(filled.size()) +
                " folds (each class's groups are spread over the folds on their own); use "
                "--kfold " +
                std::to_string(filled.size()) + " or fewer");
  return c;
}

/// One fold per joint.
inline CvScheme joint_scheme(const CvSamples& s, std::vector<int>* joints_out = nullptr) {
  std::vector<int> joints;
  CvScheme c{"leave_one_joint_out", "", "joint", joint_folds(s.joint, &joints), {}};
  if (joints.size() < 2 || joints.front() < 0)
    throw Error(s.source + ": leave-one-joint-out needs every sample's joint and at least two "
                           "joints");
  for (int j : joints) c.names.push_back(" (joint " + std::to_string(j) + ")");
  c.title = "leave-one-joint-out (" + std::to_string(joints.size()) + " joints)";
  if (joints_out) *joints_out = joints;
  return c;
}

/// One fold per (joint, class) pair.
inline CvScheme pair_scheme(const CvSamples& s, std::vector<std::pair<int, int>>* pairs_out) {
  std::vector<std::pair<int, int>> pairs;
  CvScheme c{"leave_pair_out", "", "pair", pair_folds(s.joint, s.y, &pairs), {}};
  if (pairs.size() < 2 || pairs.front().first < 0)
    throw Error(s.source + ": leave-pair-out needs every sample's joint and at least two "
                           "(joint, class) pairs");
  for (const auto& [j, k] : pairs)
    c.names.push_back(" (joint " + std::to_string(j) + ", " + s.classes.at(std::size_t(k)) + ")");
  c.title = "leave-pair-out (" + std::to_string(pairs.size()) + " pairs)";
  if (pairs_out) *pairs_out = pairs;
  return c;
}

/// One fold per group (run).
inline CvScheme run_scheme(const CvSamples& s) {
  std::vector<std::int64_t> groups;
  CvScheme c{"leave_one_run_out", "", "run", group_folds(s.group, &groups), {}};
  if (groups.size() < 2) throw Error(s.source + ": leave-one-run-out needs at least two runs");
  c.names.assign(groups.size(), "");
  c.title = "leave-one-run-out (" + std::to_string(groups.size()) + " runs)";
  return c;
}

/// A scheme's scores: each fold's accuracy, their mean and sd (n - 1), and the pooled accuracy
/// over every held-out window.
struct CvResult {
  std::vector<double> folds;
  std::vector<std::size_t> sizes; ///< held-out windows per fold
  double mean = NAN, sd = NAN, pooled = NAN;
};

/// What a fold's model is trained on: part[i] = -1 held out (scored), 0 trained on, 1 the
/// early-stopping part (none when no group is left to spare). Returns its predicted class for
/// every held-out sample, in sample order.
using FoldTrainer =
    std::function<std::vector<std::uint8_t>(int fold, const std::vector<int>& part)>;

/// Runs a scheme. `stop_fold[i] == 0` marks the grouped early-stopping part of the data (the
/// part the final model holds out); with `early_stopping` false no fold has one.
inline CvResult cross_validate(const CvScheme& scheme, const std::vector<std::uint8_t>& y,
                               const std::vector<int>& stop_fold, bool early_stopping,
                               const FoldTrainer& train) {
  if (scheme.folds.size() != y.size() || (early_stopping && stop_fold.size() != y.size()))
    throw Error("cross_validate: folds, stopping part and labels differ in number");
  CvResult r;
  std::size_t right = 0, total = 0;
  const int k = int(scheme.names.size());
  for (int f = 0; f < k; ++f) {
    std::vector<int> part(y.size());
    std::size_t trained = 0;
    for (std::size_t i = 0; i < y.size(); ++i) {
      part[i] = scheme.folds[i] == f ? -1 : early_stopping && stop_fold[i] == 0 ? 1 : 0;
      trained += part[i] == 0;
    }
    if (trained == 0) // no groups left to spare: train on the stopping part, stop on nothing
      for (auto& p : part) p = p == 1 ? 0 : p;
    const std::vector<std::uint8_t> pred = train(f, part);
    std::size_t n = 0, ok = 0;
    for (std::size_t i = 0; i < y.size(); ++i) {
      if (part[i] != -1) continue;
      if (n >= pred.size()) throw Error("cross_validate: fewer predictions than held-out samples");
      ok += pred[n++] == y[i];
    }
    if (n != pred.size()) throw Error("cross_validate: more predictions than held-out samples");
    r.folds.push_back(n ? double(ok) / double(n) : NAN);
    r.sizes.push_back(n);
    right += ok, total += n;
  }
  double mean = 0, var = 0;
  for (double v : r.folds) mean += v / double(r.folds.size());
  for (double v : r.folds)
    var += (v - mean) * (v - mean) / double(r.folds.size() > 1 ? r.folds.size() - 1 : 1);
  r.mean = mean, r.sd = std::sqrt(var);
  r.pooled = total ? double(right) / double(total) : NAN;
  return r;
}

} // namespace cacc::data
