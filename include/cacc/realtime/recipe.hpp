#pragma once
/// \file
/// The recipe a model travels with: everything that turns a log into the network's input and its
/// output into an arm state (the representation, the preprocessing, the window's rate, length
/// and lead, the class set, the operating point). One typed value, written into a model file's
/// metadata by to_metadata() and read back by recipe_of(), parsed once when the model is loaded
/// and handed on typed (docs/model-format.md lists the attributes). Nothing else parses them.
///
/// It lives in realtime/ because the loop is configured by it (stream_config()) and realtime/ is
/// the lowest room that knows every part of it (the operating point); it needs no I/O.
#include "cacc/core/error.hpp"
#include "cacc/core/parse.hpp"
#include "cacc/dsp/preprocess.hpp"
#include "cacc/dsp/window_spec.hpp"
#include "cacc/realtime/operating_point.hpp"

#include <algorithm>
#include <map>
#include <optional>
#include <string>
#include <vector>

namespace cacc {

/// What a model's inputs are made of and how its outputs are read.
struct ModelRecipe {
  std::string representation = "thesis";             ///< dsp::make_window_tensor's name of it
  dsp::PreprocessParams preprocess;                  ///< image representations' resize and CLAHE
  dsp::WindowSpec window;                            ///< rate, samples, decision point (lead)
  std::vector<std::string> classes;                  ///< the network's outputs, in order
  std::optional<rt::OperatingPoint> operating_point; ///< none: the loop's defaults
  /// A whole-arm model's joints: the log's joint ids its window's rows are, in order (a log's
  /// columns are matched by id, never by position). Empty: not recorded (a per-joint model, or
  /// one from before ids were recorded: the log's columns in order).
  std::vector<int> joint_ids;

  bool operator==(const ModelRecipe&) const = default;
};

/// The metadata attributes that make up a recipe (the class set is the file's `classes`).
inline constexpr const char* recipe_keys[] = {"representation", "preprocess", "sample_rate_hz",
                                              "window_lead",    "window_ms",  "operating_point",
                                              "joint_ids"};

/// "1 2 3": joint ids as the metadata writes them.
inline std::string joint_ids_str(const std::vector<int>& ids) {
  std::string s;
  for (int id : ids) s += (s.empty() ? "" : " ") + std::to_string(id);
  return s;
}

/// The recipe as model-file metadata: every key of recipe_keys but an absent operating point.
inline std::map<std::string, std::string> to_metadata(const ModelRecipe& r) {
  std::map<std::string, std::string> md{{"representation", r.representation},
                                        {"preprocess", dsp::to_string(r.preprocess)},
                                        {"sample_rate_hz", dsp::number_str(r.window.rate_hz())},
                                        {"window_lead", std::to_string(r.window.lead_ms())}};
  if (r.window.span_ms() != dsp::window_ms) md["window_ms"] = std::to_string(r.window.span_ms());
  if (r.operating_point) md["operating_point"] = rt::to_string(*r.operating_point);
  if (!r.joint_ids.empty()) md["joint_ids"] = joint_ids_str(r.joint_ids);
  return md;
}

/// `metadata` (a model's provenance: what trained it, when, ...) with the recipe's keys as
/// to_metadata() writes them (a key the recipe leaves out, an absent operating point, removed).
inline std::map<std::string, std::string> with_recipe(std::map<std::string, std::string> metadata,
                                                      const ModelRecipe& r) {
  for (const char* k : recipe_keys) metadata.erase(k);
  metadata.merge(to_metadata(r));
  return metadata;
}

/// The recipe a model file's metadata and class names record; absent keys mean the thesis's
/// (its image, default preprocessing, 1 kHz, centred windows) and no operating point. Throws one
/// line beginning with `where` (the file) for a key that does not parse or cannot run.
inline ModelRecipe recipe_of(const std::map<std::string, std::string>& metadata,
                             std::vector<std::string> classes, const std::string& where) {
  ModelRecipe r;
  const auto get = [&](const char* k) -> const std::string* {
    const auto it = metadata.find(k);
    return it == metadata.end() ? nullptr : &it->second;
  };
  if (const auto* v = get("representation")) {
    if (v->empty()) throw Error(where + ": representation is empty");
    r.representation = *v;
  }
  if (const auto* v = get("preprocess")) r.preprocess = dsp::parse_preprocess(*v, where);
  double rate = 1000;
  if (const auto* v = get("sample_rate_hz")) {
    rate = parse_real(*v, where + ": sample_rate_hz");
    if (dsp::window_period_ms(rate) == 0)
      throw Error(dsp::no_window_rate(where + ": sample_rate_hz " + *v));
  }
  long long span = dsp::window_ms;
  if (const auto* v = get("window_ms")) {
    span = parse_integer(*v, where + ": window_ms");
    if (span < 1 || span > 100000)
      throw Error(where + ": window_ms " + *v + " is not in 1..100000");
  }
  long long lead = 50;
  if (const auto* v = get("window_lead")) {
    lead = parse_integer(*v, where + ": window_lead");
    if (lead < 0 || lead >= span)
      throw Error(where + ": window_lead " + *v + " is not in [0, " + std::to_string(span) + ")");
  }
  r.window = dsp::window_spec_at(rate, lead, where, int(span));
  if (const auto* v = get("operating_point"))
    r.operating_point = rt::parse_operating_point(*v, where);
  if (const auto* v = get("joint_ids")) {
    std::size_t at = 0;
    while (at < v->size()) {
      const std::size_t end = std::min(v->find(' ', at), v->size());
      const long long id = parse_integer(v->substr(at, end - at), where + ": joint_ids");
      if (id < 0 || id > 1000000)
        throw Error(where + ": joint_ids: joint id " + std::to_string(id) +
                    " is not in 0..1000000");
      if (std::find(r.joint_ids.begin(), r.joint_ids.end(), int(id)) != r.joint_ids.end())
        throw Error(where + ": joint_ids: joint id " + std::to_string(id) + " appears twice");
      r.joint_ids.push_back(int(id));
      at = end + 1;
    }
    if (r.joint_ids.empty()) throw Error(where + ": joint_ids is empty");
  }
  r.classes = std::move(classes);
  return r;
}

/// The parts of an operating point a caller gives (command-line flags); the others stay the
/// recipe's. The one place flags meet the recipe.
struct OperatingPointOverride {
  std::optional<float> collision_probability;
  std::optional<int> confirm_contact, confirm_collision, hold_ms;
  bool any() const noexcept {
    return collision_probability || confirm_contact || confirm_collision || hold_ms;
  }
};

/// The recipe's operating point (the loop's defaults where it records none) with `o`'s parts in
/// place of its own; checked, errors beginning with `where`.
inline ModelRecipe with_operating_point(ModelRecipe r, const OperatingPointOverride& o,
                                        const std::string& where) {
  if (!o.any()) return r;
  rt::OperatingPoint p = r.operating_point.value_or(rt::OperatingPoint{});
  if (o.collision_probability) p.collision_probability = *o.collision_probability;
  if (o.confirm_contact) p.confirm_contact = *o.confirm_contact;
  if (o.confirm_collision) p.confirm_collision = *o.confirm_collision;
  if (o.hold_ms) p.hold_ms = *o.hold_ms;
  rt::check_operating_point(p, where);
  r.operating_point = p;
  return r;
}

/// Throws one line naming `path` when its recipe makes other inputs than `first`'s (the model at
/// `first_path`): networks joined into one ensemble must see the same windows.
inline void check_same_inputs(const ModelRecipe& first, const std::string& first_path,
                              const ModelRecipe& r, const std::string& path) {
  const auto differ = [&](const char* what, const std::string& a, const std::string& b) {
    if (a != b)
      throw Error(path + ": its " + what + " is " + b + ", " + first_path + "'s " + a +
                  ": an ensemble's networks must see the same windows");
  };
  differ("representation", first.representation, r.representation);
  differ("preprocessing", dsp::to_string(first.preprocess), dsp::to_string(r.preprocess));
  const auto window = [](const dsp::WindowSpec& w) {
    return std::to_string(w.length) + " samples, lead " + std::to_string(w.lead_ms()) + " ms, " +
           dsp::rate_str(w.rate_hz());
  };
  differ("window", window(first.window), window(r.window));
  const auto names = [](const std::vector<std::string>& v) {
    std::string s;
    for (const auto& c : v) s += (s.empty() ? "" : ", ") + c;
    return "(" + s + ")";
  };
  differ("class set", names(first.classes), names(r.classes));
  differ("joint set", "(" + joint_ids_str(first.joint_ids) + ")",
         "(" + joint_ids_str(r.joint_ids) + ")");
}

} // namespace cacc
