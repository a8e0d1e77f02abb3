#pragma once
// cacc-tune's candidates: a shape's generated header (cacc/codegen/candidate_header.hpp) compiled
// with the build tree's toolchain into a trial trainer, cached by the hash of header and
// toolchain (CACHE/HASH/cacc-trial, with its measured latency_us beside it), so that a shape is
// compiled once across trials, searches and resumes. Each built trainer's SHA-256 is recorded
// beside it (cacc-trial.sha256) and checked before the cache offers it again. The fixed net
// (--train one | none) is cacc-train itself.
#include "cacc/codegen/candidate_header.hpp"
#include "cacc/core/fingerprint.hpp"
#include "cacc/io/atomic.hpp"
#include "cacc/tune/candidate.hpp"
#include "cacc/tune/search.hpp"
#include "cacc/tune/toolchain.hpp"

#include <openssl/evp.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <map>
#include <memory>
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

/// A file's SHA-256, in hex (OpenSSL's EVP digest: a well-kept implementation, not ours).
inline std::string sha256_of(const std::filesystem::path& p) {
  std::FILE* f = std::fopen(p.c_str(), "rb");
  if (!f) throw Error(p.string() + ": cannot read it to check its SHA-256");
  std::unique_ptr<EVP_MD_CTX, void (*)(EVP_MD_CTX*)> ctx(EVP_MD_CTX_new(), EVP_MD_CTX_free);
  bool ok = ctx && EVP_DigestInit_ex(ctx.get(), EVP_sha256(), nullptr) == 1;
  unsigned char buf[1 << 16];
  for (std::size_t n; ok && (n = std::fread(buf, 1, sizeof buf, f)) > 0;)
    ok = EVP_DigestUpdate(ctx.get(), buf, n) == 1;
  ok = ok && !std::ferror(f);
  std::fclose(f);
  unsigned char md[EVP_MAX_MD_SIZE];
  unsigned len = 0;
  if (!ok || EVP_DigestFinal_ex(ctx.get(), md, &len) != 1)
    throw Error(p.string() + ": cannot read it to check its SHA-256");
  static const char* hex = "0123456789abcdef";
  std::string out;
  for (unsigned i = 0; i < len; ++i) out += hex[md[i] >> 4], out += hex[md[i] & 15];
  return out;
}

/// Where the SHA-256 of a built trial trainer is recorded: beside it, as sha256sum writes it.
inline std::filesystem::path digest_file(const std::filesystem::path& binary) {
  return binary.string() + ".sha256";
}

/// Throws one line unless the trial trainer `binary` is, byte for byte, the one built: its
/// SHA-256 against the one recorded when its build ended. `what` names who asks.
inline void check_built_digest(const std::filesystem::path& binary, const std::string& what) {
  const auto rec = digest_file(binary);
  if (!std::filesystem::exists(rec))
    throw Error(what + ": " + binary.string() + " has no recorded SHA-256 (" + rec.string() +
                "); refusing to run it (remove it to build it again)");
  const std::string text = read_text(rec.string());
  const std::string want = text.substr(0, text.find_first_of(" \n"));
  if (sha256_of(binary) != want)
    throw Error(what + ": " + binary.string() +
                " changed since it was built (its SHA-256 is not the one in " + rec.string() +
                "); refusing to run it (remove it to build it again)");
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
      // A trainer built before digests were recorded is built again; one that changed since
      // its build is refused.
      if (fs::exists(k.binary) && fs::exists(digest_file(k.binary))) {
        check_trusted_executable(k.binary, {cache_}, "the candidate cache");
        check_built_digest(k.binary, "the candidate cache");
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

  /// Records the built trainer's SHA-256 (checked whenever the cache offers it again).
  void built(Candidate& c) override {
    if (c.hash == "thesis-fixed") return;
    const std::string d = sha256_of(c.binary);
    io::write_text_atomically(digest_file(c.binary).string(), [&](std::ostream& os) {
      os << d << "  " << std::filesystem::path(c.binary).filename().string() << "\n";
    });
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
