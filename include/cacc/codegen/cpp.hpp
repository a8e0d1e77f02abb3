#pragma once
/// \file
/// What every C++ source cacc writes needs (cacc-export's model header, a tuning candidate's
/// header): string literals, and names a header can use.
#include "cacc/core/error.hpp"

#include <algorithm>
#include <cctype>
#include <regex>
#include <set>
#include <string>

namespace cacc::codegen {

/// A C++ string literal of s: every byte outside printable ASCII, the quote and the backslash
/// escaped (a newline in a model's text must not end the literal, nor open code after it).
inline std::string quoted(const std::string& s) {
  std::string o = "\"";
  for (const char ch : s) {
    const auto c = static_cast<unsigned char>(ch);
    if (c == '"' || c == '\\') {
      o += '\\', o += char(c);
    } else if (c < 0x20 || c >= 0x7f) {
      const char oct[] = {'\\', char('0' + (c >> 6)), char('0' + ((c >> 3) & 7)),
                          char('0' + (c & 7)), 0};
      o += oct;
    } else {
      o += char(c);
    }
  }
  return o + "\"";
}

/// s as the text of a `//` comment: printable ASCII as it is, every other byte and the backslash
/// as `\xNN` (a newline would end the comment and make what follows code; a backslash at a line's
/// end would splice the next line of generated code into the comment).
inline std::string comment_text(const std::string& s) {
  std::string o;
  for (const char ch : s) {
    const auto c = static_cast<unsigned char>(ch);
    if (c >= 0x20 && c < 0x7f && c != '\\') {
      o += char(c);
    } else {
      static constexpr char hex[] = "0123456789abcdef";
      o += "\\x", o += hex[c >> 4], o += hex[c & 15];
    }
  }
  return o;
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

} // namespace cacc::codegen
