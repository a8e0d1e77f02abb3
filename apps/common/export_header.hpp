#pragma once
// A model file as one C++ header (cacc-export, and a trial trainer's --export-header): the network
// type, the weights as constexpr arrays with BatchNorm folded into a per-channel scale and shift,
// the representation and preprocessing the model was trained with.
#include "cacc/core/topology.hpp"
#include "cacc/dsp/preprocess.hpp"
#include "cacc/dsp/profile.hpp"
#include "cacc/io/atomic.hpp"
#include "cacc/io/model_file.hpp"
#include "cacc/layers/detail/fold.hpp"
#include "cacc/realtime/operating_point.hpp"

#include <algorithm>
#include <cctype>
#include <cstdio>
#include <filesystem>
#include <regex>
#include <set>
#include <string>

namespace cacc::apps {

namespace export_detail {
inline std::string quoted(const std::string& s) {
  std::string o = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') o += '\\';
    o += c;
  }
  return o + "\"";
}

/// The representation's C++ type (the arm's: for a network taking `channels`).
inline std::string repr_type(const std::string& r, int channels) {
  if (r == "profile_arm" || r == "profile_arm_detrend") {
    const auto p = dsp::profile_params_for_channels(r, channels);
    if (!p)
      throw Error("a " + r + " network cannot take " + std::to_string(channels) + " channels");
    return "cacc::dsp::repr::ProfileArm<" + std::to_string(p->joints) +
           (p->detrended ? ", true>" : ">");
  }
  if (r == "thesis") return "cacc::dsp::repr::Thesis";
  if (r == "fixed_db") return "cacc::dsp::repr::FixedDb";
  if (r == "time_frequency") return "cacc::dsp::repr::TimeFrequency";
  if (r == "profile") return "cacc::dsp::repr::Profile";
  if (r == "profile_abs") return "cacc::dsp::repr::ProfileAbs";
  throw Error("representation '" + r + "' cannot be exported for the streaming classifier");
}

/// C++20's keywords and alternative tokens: a namespace named `int` passes the identifier
/// pattern and gives a header that does not compile.
inline bool is_keyword(const std::string& w) {
  static const std::set<std::string> words = {"alignas",       "alignof",     "and",
                                              "and_eq",        "asm",         "auto",
                                              "bitand",        "bitor",       "bool",
                                              "break",         "case",        "catch",
                                              "char",          "char8_t",     "char16_t",
                                              "char32_t",      "class",       "compl",
                                              "concept",       "const",       "consteval",
                                              "constexpr",     "constinit",   "const_cast",
                                              "continue",      "co_await",    "co_return",
                                              "co_yield",      "decltype",    "default",
                                              "delete",        "do",          "double",
                                              "dynamic_cast",  "else",        "enum",
                                              "explicit",      "export",      "extern",
                                              "false",         "float",       "for",
                                              "friend",        "goto",        "if",
                                              "inline",        "int",         "long",
                                              "mutable",       "namespace",   "new",
                                              "noexcept",      "not",         "not_eq",
                                              "nullptr",       "operator",    "or",
                                              "or_eq",         "private",     "protected",
                                              "public",        "register",    "reinterpret_cast",
                                              "requires",      "return",      "short",
                                              "signed",        "sizeof",      "static",
                                              "static_assert", "static_cast", "struct",
                                              "switch",        "template",    "this",
                                              "thread_local",  "throw",       "true",
                                              "try",           "typedef",     "typeid",
                                              "typename",      "union",       "unsigned",
                                              "using",         "virtual",     "void",
                                              "volatile",      "wchar_t",     "while",
                                              "xor",           "xor_eq"};
  return words.count(w) > 0;
}

/// A namespace name a header can open: identifiers joined by `::`, none a keyword or reserved
/// (a double underscore, or an underscore and a capital letter at the start).
inline void check_namespace(const std::string& ns) {
  if (!std::regex_match(ns, std::regex("[A-Za-z_][A-Za-z0-9_]*(::[A-Za-z_][A-Za-z0-9_]*)*")))
    throw Error("--namespace '" + ns + "' is not a C++ namespace name");
  std::size_t at = 0;
  while (at <= ns.size()) {
    const std::size_t end = std::min(ns.find("::", at), ns.size());
    const std::string part = ns.substr(at, end - at);
    if (is_keyword(part)) throw Error("--namespace '" + ns + "': '" + part + "' is a C++ keyword");
    if (part.find("__") != std::string::npos ||
        (part.size() > 1 && part[0] == '_' && std::isupper(static_cast<unsigned char>(part[1]))))
      throw Error("--namespace '" + ns + "': '" + part + "' is reserved for the implementation");
    at = end + 2;
  }
}

} // namespace export_detail

/// Writes `out` atomically; m must have been loaded with topo, `type` names the C++ network type
/// (`name` is what the comment calls it).
inline void write_model_header(const std::string& model, const io::Model& m, const Topology& topo,
                               const std::string& type, const std::string& name,
                               const std::string& ns, const std::string& out) {
  using namespace export_detail;
  check_namespace(ns);
  const auto& md = m.info.metadata;
  const std::string rep = dsp::representation_of(md);
  const std::string pre = md.count("preprocess") ? md.at("preprocess") : "";
  const std::string lead = md.count("window_lead") ? md.at("window_lead") : "50";
  const auto recorded = rt::operating_point_of(md, model);
  const rt::OperatingPoint op = recorded.value_or(rt::OperatingPoint{});
  io::write_text_atomically(out, [&](std::ostream& os) {
    os << "#pragma once\n// Generated by cacc-export from "
       << std::filesystem::path(model).filename().string() << " (" << name
       << "). Do not edit: export again.\n"
       << "// BatchNorm layers hold their folded form: gamma = scale, beta = shift, mean 0, var "
          "1.\n#include \"cacc/core/weights.hpp\"\n#include \"cacc/dsp/representation.hpp\"\n"
          "#include \"cacc/layers/layers.hpp\"\n#include \"cacc/models/profile.hpp\"\n"
          "#include \"cacc/models/thesis.hpp\"\n\n#include "
          "<iterator>\n\n"
       << "namespace " << ns << " {\n\n"
       << "using Net = " << type << ";\n"
       << "using Representation = " << repr_type(rep, topo.input.c) << ";\n"
       << "inline constexpr const char* topology = " << quoted(topo.str()) << ";\n"
       << "inline constexpr const char* preprocess = " << quoted(pre) << ";\n"
       << "inline constexpr int window_lead = " << std::stoi(lead) << ";\n"
       << "// The operating point " << (recorded ? "the model records" : "of the loop's defaults")
       << " (a StreamConfig's collision_probability, confirm[1], confirm[2], hold_ticks).\n"
       << "inline constexpr bool has_operating_point = " << (recorded ? "true" : "false")
       << ";\ninline constexpr float collision_probability = " <<
        [&] {
          char b[40]; // "%#.9g": always a decimal point, so that the 'f' makes a literal
          std::snprintf(b, sizeof b, "%#.9gf", double(op.collision_probability));
          return std::string(b);
        }()
       << ";\ninline constexpr int confirm_contact = " << op.confirm_contact
       << ", confirm_collision = " << op.confirm_collision << ", hold_ms = " << op.hold_ms << ";\n"
       << "inline constexpr const char* classes[] = {";
    for (std::size_t c = 0; c < m.info.classes.size(); ++c)
      os << (c ? ", " : "") << quoted(m.info.classes[c]);
    os << "};\n\nnamespace data {\n";
    char buf[32];
    for (std::size_t i = 0; i < topo.layers.size(); ++i) {
      auto arrays = m.weights.layers[i].arrays;
      if (topo.layers[i].kind == "batchnorm") { // fold: s = g / sqrt(v + eps), t = b - m s
        const auto a = cacc::detail::bn_affine(m.weights.layers[i]);
        for (std::size_t c = 0; c < a.s.size(); ++c)
          arrays[0][c] = float(a.s[c]), arrays[1][c] = float(a.t[c]), arrays[2][c] = 0.0f,
          arrays[3][c] = 1.0f;
      }
      for (std::size_t k = 0; k < arrays.size(); ++k) {
        os << "inline constexpr float l" << i << "_" << k << "[" << arrays[k].size() << "] = { // "
           << topo.group_name(i) << "/" << topo.layers[i].params[k].name << "\n";
        for (std::size_t j = 0; j < arrays[k].size(); ++j) {
          std::snprintf(buf, sizeof buf, "%.8ef,", double(arrays[k][j])); // 9 digits: exact
          os << buf << ((j + 1) % 8 ? "" : "\n");
        }
        os << "};\n";
      }
    }
    os << "} // namespace data\n\n/// The weights, for cacc::make_network<Net> or a streaming "
          "classifier (allocates: call it before the loop).\ninline cacc::Weights weights() {\n"
          "  cacc::Weights w;\n  w.layers.resize("
       << topo.layers.size() << ");\n";
    for (std::size_t i = 0; i < topo.layers.size(); ++i) {
      for (std::size_t k = 0; k < m.weights.layers[i].arrays.size(); ++k)
        os << "  w.layers[" << i << "].arrays.emplace_back(std::begin(data::l" << i << "_" << k
           << "), std::end(data::l" << i << "_" << k << "));\n";
      if (topo.layers[i].kind == "batchnorm") // folded: var + eps must stay exactly 1
        os << "  w.layers[" << i << "].epsilon = 1e-300;\n";
    }
    os << "  return w;\n}\n\n} // namespace " << ns << "\n";
  });
}

} // namespace cacc::apps
