#pragma once
/// \file
/// A trial of a search as trials.jsonl records it, and that log's resume rules (docs/tuning.md,
/// "Trials" and "Resuming"). The log has one JSON object per state change of a trial, appended
/// and flushed as it happens, so a search killed at any moment leaves a log whose last line at
/// worst is cut off. A resumed search takes every finished trial (completed, failed, rejected)
/// as it was, keyed by its configuration, epochs and Hyperband place, and runs the others again.
#include "cacc/core/error.hpp"
#include "cacc/tune/space.hpp"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <map>
#include <optional>
#include <ostream>
#include <set>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace cacc::tune {

/// pending -> running -> completed | failed, or pending -> rejected (over the latency budget);
/// running -> retrying -> pending when a timed-out trial or a lost worker's trial runs again.
enum class TrialState { pending, running, retrying, completed, failed, rejected };

inline constexpr std::array<std::pair<TrialState, std::string_view>, 6> trial_state_names{{
    {TrialState::pending, "pending"},
    {TrialState::running, "running"},
    {TrialState::retrying, "retrying"},
    {TrialState::completed, "completed"},
    {TrialState::failed, "failed"},
    {TrialState::rejected, "rejected"},
}};

/// The state's name in trials.jsonl ("status").
inline std::string name(TrialState s) {
  for (const auto& [state, text] : trial_state_names)
    if (state == s) return std::string(text);
  return "unknown";
}

inline std::ostream& operator<<(std::ostream& os, TrialState s) { return os << name(s); }

/// The state of a "status" name; an unknown name throws (a log of another program or version).
inline TrialState trial_state(std::string_view text) {
  for (const auto& [state, name] : trial_state_names)
    if (name == text) return state;
  throw Error("unknown trial status '" + std::string(text) + "'");
}

/// What trials.jsonl records of a trial.
struct TrialRecord {
  int id = -1;
  Config config;    ///< parameter name -> value
  std::string hash; ///< its candidate (the compiled shape)
  int epochs = 0;   ///< its budget
  int bracket = -1; ///< Hyperband's bracket and round (-1: not Hyperband)
  int round = -1;
  int parent = -1; ///< Hyperband: the trial of the previous round it goes on from
  TrialState state = TrialState::pending;
  double objective = NAN; ///< larger is better (cacc-tune records val_loss negated)
  double train_seconds = 0;
  double peak_rss_mb = NAN; ///< the trainer process's peak resident memory (NaN: not known)
  nlohmann::json metrics;   ///< the trial trainer's result (null: none yet)
  std::string error;

  /// Identifies the trial across runs of a search: configuration, epochs and Hyperband place.
  std::string key() const {
    return nlohmann::json{{"c", config}, {"e", epochs}, {"b", bracket}, {"r", round}}.dump();
  }
  bool finished() const {
    return state == TrialState::completed || state == TrialState::failed ||
           state == TrialState::rejected;
  }
};

/// What a log line says beside the trial: the search's clock and the trial's candidate.
struct LineContext {
  double elapsed_seconds = 0; ///< since the search started (a resumed one's clock goes on)
  std::time_t time = 0;       ///< wall-clock time of the change
  std::optional<double> compile_seconds;
  bool compile_cached = false; ///< the candidate came from the cache (no compile this search)
  std::optional<double> latency_us;
};

/// The trials.jsonl line of a state change.
inline nlohmann::json log_line(const TrialRecord& t, const LineContext& c) {
  nlohmann::json j = {{"trial_id", t.id},
                      {"config", t.config},
                      {"hash", t.hash},
                      {"status", name(t.state)},
                      {"epochs", t.epochs},
                      {"time", c.time},
                      {"elapsed_seconds", c.elapsed_seconds}};
  if (t.bracket >= 0) j["bracket"] = t.bracket, j["round"] = t.round, j["parent"] = t.parent;
  if (std::isfinite(t.objective)) j["objective"] = t.objective;
  if (!t.metrics.is_null()) j["metrics"] = t.metrics;
  if (t.state == TrialState::completed || t.state == TrialState::failed)
    j["train_seconds"] = t.train_seconds;
  if (std::isfinite(t.peak_rss_mb)) j["peak_rss_mb"] = std::round(t.peak_rss_mb * 10) / 10;
  if (c.compile_seconds) {
    j["compile_seconds"] = *c.compile_seconds;
    j["compile_cached"] = c.compile_cached;
  }
  if (c.latency_us) j["latency_us"] = *c.latency_us;
  if (!t.error.empty()) j["error"] = t.error;
  return j;
}

/// The trial a log line records (nlohmann::json's exceptions or cacc::Error when it is not one).
inline TrialRecord record_of(const nlohmann::json& j) {
  TrialRecord t;
  t.id = j.at("trial_id").get<int>();
  t.config = j.at("config");
  if (!t.config.is_object()) throw Error("its config is not an object");
  t.hash = j.value("hash", "");
  t.epochs = j.value("epochs", 0);
  t.bracket = j.value("bracket", -1);
  t.round = j.value("round", -1);
  t.parent = j.value("parent", -1);
  t.state = trial_state(j.at("status").get<std::string>());
  t.objective =
      j.contains("objective") && j["objective"].is_number() ? j["objective"].get<double>() : NAN;
  t.train_seconds = j.value("train_seconds", 0.0);
  t.peak_rss_mb = j.contains("peak_rss_mb") && j["peak_rss_mb"].is_number()
                      ? j["peak_rss_mb"].get<double>()
                      : NAN;
  if (j.contains("metrics")) t.metrics = j["metrics"];
  t.error = j.value("error", "");
  return t;
}

/// trials.jsonl of a work directory.
class TrialLog {
public:
  explicit TrialLog(std::filesystem::path path) : path_(std::move(path)) {}
  const std::filesystem::path& path() const noexcept { return path_; }

  /// Appends one line and flushes it; a write that fails throws, naming the file.
  void append(const nlohmann::json& line) const {
    std::ofstream os(path_, std::ios::app);
    os << line.dump() << "\n";
    os.flush();
    if (!os) throw Error(path_.string() + ": cannot write");
  }

  /// What a resumed search takes from the log.
  struct Resume {
    std::map<std::string, TrialRecord> finished; ///< by key(): each trial's finished record
    int next_id = 0;                             ///< the first id no line uses
    double elapsed_seconds = 0; ///< the clock of the earlier runs: the largest on record
    double train_seconds = 0;   ///< the trials' training time on record
    double compile_seconds = 0; ///< one real compile per candidate (cached ones are not counted)
    int cut_off_line = 0;       ///< the last line, cut off (a kill mid-write) and ignored; 0: none
  };

  /// Reads the log (absent: an empty one). Only the last line may be cut off; any other line
  /// that is not a trial record throws, naming the file and the line.
  Resume load() const {
    Resume r;
    std::ifstream is(path_);
    std::vector<std::string> lines;
    for (std::string l; std::getline(is, l);) lines.push_back(l);
    std::size_t last = lines.size();
    while (last > 0 && lines[last - 1].empty()) --last;
    std::map<std::string, double> compiled; // hash -> seconds of its one real compile
    for (std::size_t n = 1; n <= last; ++n) {
      const std::string& l = lines[n - 1];
      if (l.empty()) continue;
      const std::string where = path_.string() + ": line " + std::to_string(n);
      nlohmann::json j;
      try {
        j = nlohmann::json::parse(l);
      } catch (const nlohmann::json::exception&) {
        if (n != last) throw Error(where + " is corrupt (not JSON) and more trials follow it");
        r.cut_off_line = int(n);
        continue;
      }
      TrialRecord t;
      try {
        t = record_of(j);
      } catch (const std::exception& e) {
        throw Error(where + " is not a trial record (" + e.what() + ")");
      }
      r.train_seconds += t.train_seconds;
      r.elapsed_seconds = std::max(r.elapsed_seconds, j.value("elapsed_seconds", 0.0));
      if (j.contains("compile_seconds") && j["compile_seconds"].is_number() &&
          !j.value("compile_cached", true))
        compiled[t.hash] = j["compile_seconds"].get<double>();
      r.next_id = std::max(r.next_id, t.id + 1);
      if (t.finished()) r.finished[t.key()] = t;
    }
    for (const auto& [hash, seconds] : compiled) r.compile_seconds += seconds;
    return r;
  }

private:
  std::filesystem::path path_;
};

} // namespace cacc::tune
