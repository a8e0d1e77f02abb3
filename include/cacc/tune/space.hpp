#pragma once
/// \file
/// A tuning search space as data (docs/tuning.md): named parameters, each a finite list of values
/// with a default. Shape parameters (`"role": "shape"`: family, filters, units) change the compiled
/// network; every other parameter is passed to the trial trainer as its `"flag"` and never causes
/// a rebuild. A configuration is a JSON object {name: value}.
#include "cacc/core/error.hpp"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cstdint>
#include <fstream>
#include <set>
#include <string>
#include <vector>

namespace cacc::tune {

using Config = nlohmann::json; // an object: parameter name -> value

/// A parameter value as a trial trainer's flag takes it: strings as they are, numbers as JSON
/// writes them.
inline std::string flag_text(const nlohmann::json& v) {
  return v.is_string() ? v.get<std::string>() : v.dump();
}

struct Param {
  std::string name;
  std::vector<nlohmann::json> values;
  nlohmann::json value_default;
  bool shape = false;
  std::string flag; ///< the trial trainer's flag (run-time parameters)
  bool categorical() const { return values.front().is_string(); }
  std::size_t index_of(const nlohmann::json& v) const {
    for (std::size_t i = 0; i < values.size(); ++i)
      if (values[i] == v) return i;
    throw Error("parameter " + name + ": " + v.dump() + " is not one of its values");
  }
};

class Space {
public:
  std::vector<Param> params;

  /// The shape parameters cacc-tune knows how to compile: the network family ("thesis": the
  /// 2-D ThesisFamily, "profile": the 1-D ProfileFamily) and its filters and units.
  static bool known_shape(const std::string& n) {
    return n == "family" || n == "filters" || n == "units";
  }
  static bool known_family(const nlohmann::json& v) { return v == "thesis" || v == "profile"; }

  static Space parse(const nlohmann::json& j, const std::string& where) {
    auto fail = [&](const std::string& m) { throw Error(where + ": " + m); };
    if (!j.is_object() || !j.contains("parameters") || !j["parameters"].is_array())
      fail("a search space is an object with a \"parameters\" array");
    if (j["parameters"].empty()) fail("the search space has no parameters");
    Space s;
    std::set<std::string> names;
    for (const auto& p : j["parameters"]) {
      if (!p.is_object() || !p.contains("name") || !p["name"].is_string())
        fail("every parameter needs a \"name\"");
      Param q;
      q.name = p["name"].get<std::string>();
      if (!names.insert(q.name).second) fail("parameter " + q.name + " appears twice");
      if (!p.contains("values") || !p["values"].is_array() || p["values"].empty())
        fail("parameter " + q.name + " has no values");
      for (const auto& v : p["values"]) {
        if (!v.is_number() && !v.is_string())
          fail("parameter " + q.name + ": values are numbers or strings");
        if (v.is_string() != p["values"][0].is_string())
          fail("parameter " + q.name + " mixes numbers and strings");
        if (std::find(q.values.begin(), q.values.end(), v) != q.values.end())
          fail("parameter " + q.name + " lists " + v.dump() + " twice");
        q.values.push_back(v);
      }
      if (!p.contains("default")) fail("parameter " + q.name + " has no default");
      q.value_default = p["default"];
      if (std::find(q.values.begin(), q.values.end(), q.value_default) == q.values.end())
        fail("parameter " + q.name + ": its default " + q.value_default.dump() +
             " is not one of its values");
      const std::string role = p.value("role", "run-time");
      if (role == "shape") {
        if (!known_shape(q.name))
          fail("shape parameter " + q.name +
               " is not one cacc-tune can compile (family, filters, units)");
        for (const auto& v : q.values)
          if (q.name == "family"
                  ? !known_family(v)
                  : !v.is_number_integer() || v.get<int>() < 1 || v.get<int>() > 4096)
            fail("shape parameter " + q.name + ": " + v.dump() +
                 (q.name == "family" ? " is not a family (\"thesis\", \"profile\")"
                                     : " is not a size in [1, 4096]"));
        q.shape = true;
      } else if (role == "run-time") {
        q.flag = p.value("flag", "");
        if (q.flag.rfind("--", 0) != 0)
          fail("run-time parameter " + q.name + " needs the trial's \"flag\" (e.g. \"--dropout\")");
      } else {
        fail("parameter " + q.name + ": role is \"shape\" or \"run-time\", not \"" + role + "\"");
      }
      s.params.push_back(std::move(q));
    }
    return s;
  }

  static Space load(const std::string& path) {
    std::ifstream is(path);
    if (!is) throw Error(path + ": cannot open the search space");
    nlohmann::json j;
    try {
      j = nlohmann::json::parse(is);
    } catch (const nlohmann::json::exception& e) {
      throw Error(path + ": not JSON (" + std::string(e.what()) + ")");
    }
    return parse(j, path);
  }

  const Param& param(const std::string& n) const {
    for (const auto& p : params)
      if (p.name == n) return p;
    throw Error("the search space has no parameter " + n);
  }
  bool has(const std::string& n) const {
    return std::any_of(params.begin(), params.end(), [&](const Param& p) { return p.name == n; });
  }

  /// Only `names` keep their values; every other parameter is fixed at its default.
  void search_only(const std::vector<std::string>& names) {
    for (const auto& n : names) (void)param(n);
    for (auto& p : params)
      if (std::find(names.begin(), names.end(), p.name) == names.end())
        p.values = {p.value_default};
  }
  /// Removes parameters that do not apply (the fixed net has no shape to search).
  void drop(const std::vector<std::string>& names) {
    std::erase_if(params, [&](const Param& p) {
      return std::find(names.begin(), names.end(), p.name) != names.end();
    });
  }
  /// Fixes one parameter at a value (which must be one of its values).
  void fix(const std::string& n, const nlohmann::json& v) {
    for (auto& p : params)
      if (p.name == n) {
        (void)p.index_of(v);
        p.values = {v}, p.value_default = v;
        return;
      }
    throw Error("the search space has no parameter " + n);
  }

  std::size_t size() const {
    std::size_t n = 1;
    for (const auto& p : params) n *= p.values.size();
    return n;
  }
  /// Configuration number k of size(), mixed radix, the first parameter fastest.
  Config at(std::size_t k) const {
    Config c = Config::object();
    for (const auto& p : params) {
      c[p.name] = p.values[k % p.values.size()];
      k /= p.values.size();
    }
    return c;
  }
  std::size_t index(const Config& c) const {
    std::size_t k = 0, mul = 1;
    for (const auto& p : params) {
      if (!c.contains(p.name)) throw Error("configuration " + c.dump() + " lacks " + p.name);
      k += p.index_of(c[p.name]) * mul;
      mul *= p.values.size();
    }
    return k;
  }
  Config defaults() const {
    Config c = Config::object();
    for (const auto& p : params) c[p.name] = p.value_default;
    return c;
  }

  /// Coordinates for the Gaussian process: a number's rank among its sorted values scaled to
  /// [0, 1] (a log-spaced list is then evenly spaced), a string one-hot; fixed parameters drop out.
  std::vector<double> encode(const Config& c) const {
    std::vector<double> x;
    for (const auto& p : params) {
      if (p.values.size() < 2) continue;
      const std::size_t i = p.index_of(c.at(p.name));
      if (p.categorical()) {
        for (std::size_t k = 0; k < p.values.size(); ++k) x.push_back(k == i ? 1.0 : 0.0);
      } else {
        std::size_t rank = 0;
        for (const auto& v : p.values) rank += v.get<double>() < p.values[i].get<double>();
        x.push_back(double(rank) / double(p.values.size() - 1));
      }
    }
    return x;
  }

  /// The shape part of a configuration ({filters, units}), which names the compiled candidate.
  Config shape_of(const Config& c) const {
    Config s = Config::object();
    for (const auto& p : params)
      if (p.shape) s[p.name] = c.at(p.name);
    return s;
  }
};

} // namespace cacc::tune
