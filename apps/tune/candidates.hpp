#pragma once
// cacc-tune's candidates: a shape's generated header (cacc/codegen/candidate_header.hpp) compiled
// with the build tree's toolchain into a trial trainer, cached by the hash of header and
// toolchain (CACHE/HASH/cacc-trial, with its measured latency_us beside it), so that a shape is
// compiled once across trials, searches and resumes. The fixed net (--train one | none) is
// cacc-train itself.
#include "cacc/codegen/candidate_header.hpp"
#include "cacc/core/fingerprint.hpp"
#include "cacc/io/atomic.hpp"
#include "cacc/tune/candidate.hpp"
#include "cacc/tune/search.hpp"
#include "cacc/tune/toolchain.hpp"

#include <filesystem>
#include <map>
#include <string>

namespace cacc::tune {

class CandidateCache : public Candidates {
public:
  CandidateCache(const SearchOptions& o, const Space& space, Toolchain tc,
                 std::filesystem::path bin_dir, int classes)
      : space_(space), tc_(std::move(tc)), bin_dir_(std::move(bin_dir)), classes_(classes),
        fixed_(o.fixed_net()) {
    namespace fs = std::filesystem;
    // absolute: the compiler looks for the candidate header from the trial source's directory
    work_ = fs::absolute(o.work_dir).lexically_normal();
    cache_ = o.cache_dir.empty() ? work_ / "cache" : fs::absolute(o.cache_dir).lexically_normal();
  }

  Candidate& of(const Config& config) override {
    namespace fs = std::filesystem;
    if (fixed_) {
      auto& k = cands_["thesis-fixed"];
      if (k.hash.empty()) {
        k.hash = "thesis-fixed", k.type = "cacc::models::ThesisNet";
        k.binary = (bin_dir_ / "cacc-train").string(), k.extra = {"--net", "thesis"};
        k.state = Candidate::ready;
      }
      return k;
    }
    const Config shape = space_.shape_of(config);
    const auto net = CandidateShape::of(shape, classes_);
    const std::string header = codegen::candidate_header(net, config_str(shape), shape.dump());
    Fnv1a f;
    f.add(header), f.add(tc_.fingerprint);
    const std::string h = f.hex();
    auto& k = cands_[h];
    if (k.hash.empty()) {
      k.hash = h, k.type = net.type();
      headers_[h] = header;
      k.binary = (cache_ / h / "cacc-trial").string();
      if (fs::exists(k.binary)) k.state = Candidate::ready, k.cached = true;
      if (const auto lat = cache_ / h / "latency_us"; k.cached && fs::exists(lat))
        k.latency_us = std::stod(read_text(lat));
    }
    return k;
  }

  /// Writes the candidate's header (into the cache and WORK/candidates) and gives its compile
  /// and link.
  Build build(Candidate& c) override {
    namespace fs = std::filesystem;
    const fs::path dir = cache_ / c.hash;
    fs::create_directories(dir);
    fs::create_directories(work_ / "candidates");
    const std::string& header = headers_.at(c.hash);
    for (const fs::path& p : {work_ / "candidates" / (c.hash + ".hpp"), dir / "candidate.hpp"})
      io::write_text_atomically(p.string(), [&](std::ostream& os) { os << header; });
    const fs::path log = dir / "compile.log", object = dir / "trial.o";
    fs::remove(log);
    Build b;
    b.compile.log = b.link.log = c.build_log = log.string();
    b.tmp = (dir / "cacc-trial.tmp").string(), b.binary = c.binary;
    auto& cc = b.compile.argv;
    if (!tc_.launcher.empty()) cc.push_back(tc_.launcher);
    cc.push_back(tc_.compiler);
    for (const auto& a : tc_.compile) cc.push_back(a);
    cc.push_back("-DCACC_CANDIDATE_HEADER=\"" + (dir / "candidate.hpp").string() + "\"");
    cc.insert(cc.end(), {"-c", tc_.source, "-o", object.string()});
    b.link.argv = {tc_.compiler, object.string()};
    for (const auto& a : tc_.link) b.link.argv.push_back(a);
    b.link.argv.insert(b.link.argv.end(), {"-o", b.tmp});
    b.object = object.string();
    return b;
  }

  void keep_latency(Candidate& c, double us) override {
    c.latency_us = us;
    if (c.hash != "thesis-fixed")
      io::write_text_atomically((cache_ / c.hash / "latency_us").string(),
                                [&](std::ostream& os) { os << us << "\n"; });
  }

private:
  const Space& space_;
  Toolchain tc_;
  std::filesystem::path bin_dir_, work_, cache_;
  int classes_;
  bool fixed_;
  std::map<std::string, Candidate> cands_;
  std::map<std::string, std::string> headers_;
};

} // namespace cacc::tune
