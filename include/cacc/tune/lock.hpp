#pragma once
/// \file
/// One search at a time in a work directory: a second `cacc-tune --resume` on a busy directory ran
/// beside the first, both appending to trials.jsonl (5 trials recorded where 3 were asked, one
/// configuration finished twice). The lock is an flock(2) on `DIR/.lock`, which holds the owner's
/// pid for the refusal's message; the kernel releases it when the process ends however it ends,
/// so a killed search never leaves a stale lock behind.
#include "cacc/core/error.hpp"

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <string>

namespace cacc::tune {

class WorkDirLock {
public:
  /// The lock file's name inside the work directory.
  static constexpr const char* file_name = ".lock";

  /// Takes the lock of `dir` (which must exist), or throws one line naming the directory and the
  /// pid of the process that holds it.
  explicit WorkDirLock(const std::filesystem::path& dir) {
    const std::string path = (dir / file_name).string();
    fd_ = ::open(path.c_str(), O_RDWR | O_CREAT | O_NOFOLLOW | O_CLOEXEC, 0644);
    if (fd_ < 0)
      throw Error(dir.string() + ": cannot lock the work directory (" + std::strerror(errno) + ")");
    if (::flock(fd_, LOCK_EX | LOCK_NB) != 0) {
      const int err = errno;
      char pid[32] = {};
      const ssize_t n = ::pread(fd_, pid, sizeof pid - 1, 0);
      ::close(fd_);
      fd_ = -1;
      std::string who = n > 0 ? std::string(pid, std::size_t(n)) : std::string();
      while (!who.empty() && (who.back() == '\n' || who.back() == ' ')) who.pop_back();
      if (err == EWOULDBLOCK)
        throw Error(dir.string() + ": another cacc-tune (pid " + (who.empty() ? "?" : who) +
                    ") is running a search in this work directory; wait for it to end, or "
                    "choose another --work-dir");
      throw Error(dir.string() + ": cannot lock the work directory (" + std::strerror(err) + ")");
    }
    const std::string me = std::to_string(::getpid()) + "\n";
    // The pid is only for the messages: the lock holds whether or not it is written.
    if (::ftruncate(fd_, 0) == 0) (void)!::pwrite(fd_, me.data(), me.size(), 0);
  }
  WorkDirLock(const WorkDirLock&) = delete;
  WorkDirLock& operator=(const WorkDirLock&) = delete;
  ~WorkDirLock() {
    if (fd_ >= 0) ::close(fd_); // closing releases the flock
  }

private:
  int fd_ = -1;
};

} // namespace cacc::tune
