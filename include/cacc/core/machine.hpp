#pragma once
/// \file
/// Facts about the machine a program runs on that the trainer and the search both size their
/// work by.
#include <cstddef>
#include <fstream>
#include <string>

namespace cacc {

/// This machine's physical memory in bytes (/proc/meminfo's MemTotal; 0: unknown).
inline std::size_t machine_memory() {
  std::ifstream is("/proc/meminfo");
  std::string key, unit;
  for (std::size_t kib; is >> key >> kib >> unit;)
    if (key == "MemTotal:") return kib * 1024;
  return 0;
}

} // namespace cacc
