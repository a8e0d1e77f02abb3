// libFuzzer target: the header cacc-export writes (cacc/codegen/model_header.hpp), with every
// text a model file brings in chosen by the input: its file name (written into a comment) and its
// class names (string literals). The rule checked beyond "writes or refuses": the header is the
// same program whatever those texts are. Its code with comments and string literals taken out
// must be the code of a header made from plain texts, and each string literal must read back
// (as C++ would unescape it) to exactly the text it was made from: nothing of the input can
// become code in a controller's build.
#include "cacc/codegen/model_header.hpp"
#include "cacc/core/sequential.hpp"
#include "cacc/layers/layers.hpp"
#include "fuzz_common.hpp"

#include <cstdio>
#include <fstream>
#include <iterator>
#include <stdexcept>

namespace {

using Net = cacc::Sequential<cacc::Input<1, 4, 2>, cacc::Flatten, cacc::Dense<3>, cacc::Softmax>;

/// The header's code without comments and string literals (whitespace dropped), and the literals'
/// values, unescaped. Throws std::logic_error (a finding) on a literal or comment that does not
/// end, or an escape the generator never writes.
struct Lexed {
  std::string code;
  std::vector<std::string> strings;
};
Lexed lex(const std::string& s) {
  Lexed out;
  for (std::size_t i = 0; i < s.size();) {
    if (s.compare(i, 2, "//") == 0) {
      const std::size_t e = s.find('\n', i);
      if (e == std::string::npos) throw std::logic_error("a comment at the end of the header");
      if (s[e - 1] == '\\') throw std::logic_error("a comment spliced into the next line");
      i = e + 1;
    } else if (s.compare(i, 2, "/*") == 0) {
      const std::size_t e = s.find("*/", i + 2);
      if (e == std::string::npos) throw std::logic_error("an unterminated /* comment");
      i = e + 2;
    } else if (s[i] == '"') {
      std::string v;
      for (++i;; ++i) {
        if (i >= s.size() || s[i] == '\n') throw std::logic_error("an unterminated string");
        if (s[i] == '"') break;
        if (s[i] != '\\') {
          v += s[i];
          continue;
        }
        const char c = i + 1 < s.size() ? s[i + 1] : 0;
        if (c == '"' || c == '\\') {
          v += c, ++i;
        } else if (c >= '0' && c <= '7' && i + 3 < s.size()) {
          v += char((c - '0') << 6 | (s[i + 2] - '0') << 3 | (s[i + 3] - '0')), i += 3;
        } else {
          throw std::logic_error("an escape the generator does not write");
        }
      }
      ++i;
      out.code += "\"\"";
      out.strings.push_back(v);
    } else {
      if (s[i] != ' ' && s[i] != '\n' && s[i] != '\t' && s[i] != '\r') out.code += s[i];
      ++i;
    }
  }
  return out;
}

std::string header(const std::string& model_name, const std::vector<std::string>& classes) {
  static const cacc::Topology topo = Net::topology();
  cacc::io::Model m;
  m.info.classes = classes;
  m.weights = cacc::Weights::zeros(topo);
  cacc::ModelRecipe r;
  r.representation = "profile";
  r.classes = classes;
  const std::string out = (cacc::fuzz::scratch() / "model.hpp").string();
  cacc::codegen::write_model_header((cacc::fuzz::scratch() / model_name).string(), m, r, topo,
                                    "cacc::models::Candidate", "Candidate", "fz", out);
  std::ifstream in(out, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), {}};
}

} // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  // The texts: the input split at its zero bytes (a name holds none: a path cannot).
  std::vector<std::string> parts(1);
  for (std::size_t i = 0; i < size && parts.size() <= 4; ++i)
    data[i] ? parts.back() += char(data[i]) : parts.emplace_back();
  parts.resize(4);
  std::string name = parts[0];
  for (char& c : name)
    if (c == '/') c = '_'; // a file name, not a path
  if (name.empty() || name == "." || name == "..") name = "m.h5";
  const std::vector<std::string> classes = {parts[1], parts[2], parts[3]};
  static const Lexed plain = lex(header("m.h5", {"a", "b", "c"}));
  return cacc::fuzz::refuse_or_read([&] {
    const Lexed got = lex(header(name, classes));
    if (got.code != plain.code) throw std::logic_error("input text became code in the header");
    if (got.strings.size() != plain.strings.size() ||
        !std::equal(classes.begin(), classes.end(), got.strings.end() - 3))
      throw std::logic_error("a class name does not read back from its string literal");
  });
}
