#pragma once
/// \file
/// cacc's version: the one place it is written. CMake's project() reads it from here, every app
/// prints it with --version, and every model file records the version that wrote it.
namespace cacc {

inline constexpr int version_major = 0;
inline constexpr int version_minor = 1;
inline constexpr int version_patch = 0;
inline constexpr const char* version = "0.1.0";

} // namespace cacc
