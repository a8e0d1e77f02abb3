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

#include <sys/stat.h>
#include <unistd.h>

#include <filesystem>
#include <map>
#include <string>
#include <vector>

namespace cacc::tune {

/// Throws one line unless `binary` is a program cacc-tune may run: a regular file inside one of
/// `roots` (the candidate cache, the build's bin directory), owned by this user or root, and
/// neither it nor a directory between it and its root writable by others. best.json and the
/// cache are files anybody with write access to the work directory could change: `--train pred`
/// ran whatever best.json named, and a cached cacc-trial ran unchecked.
inline void check_trusted_executable(const std::filesystem::path& binary,
                                     const std::vector<std::filesystem::path>& roots,
                                     const std::string& what) {
  namespace fs = std::filesystem;
  std::error_code ec;
  const fs::path file = fs::canonical(binary, ec);
  if (ec || !fs::is_regular_file(file))
    throw Error(what + ": " + binary.string() + " is no program (missing or not a file)");
  const auto trusted = [](const fs::path& p) {
    struct stat st {};
    return ::stat(p.c_str(), &st) == 0 && (st.st_uid == ::geteuid() || st.st_uid == 0) &&
           (st.st_mode & (S_IWGRP | S_IWOTH)) == 0;
  };
  for (const auto& r : roots) {
    const fs::path root = fs::weakly_canonical(r, ec);
    if (ec) continue;
    const fs::path rel = file.lexically_relative(root);
    if (rel.empty() || *rel.begin() == "..") continue;
    for (fs::path p = file; p != root.parent_path() && !p.empty(); p = p.parent_path()) {
      if (!trusted(p))
        throw Error(what + ": " + file.string() + ": " + p.string() +
                    " is writable by others or owned by another user; refusing to run it");
      if (p == root) break;
    }
    return;
  }
  throw Error(what + ": " + file.string() +
              " is not a trial trainer of this cacc-tune (not inside its candidate cache or " +
              "its bin directory); refusing to run it");
}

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
      if (fs::exists(k.binary)) {
        check_trusted_executable(k.binary, {cache_}, "the candidate cache");
        k.state = Candidate::ready, k.cached = true;
      }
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
