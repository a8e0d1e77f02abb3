#pragma once
/// \file
/// A model file's metadata checked when it is loaded, not when it is first used: every attribute
/// that shapes the network's inputs must parse strictly and hold a value the pipeline can apply.
/// (A model whose preprocess said tiles=0 used to die of SIGFPE inside OpenCV; window_lead "abc"
/// was read as 0.)
#include "cacc/data/windows.hpp"
#include "cacc/dsp/preprocess.hpp"
#include "cacc/realtime/operating_point.hpp"

#include <map>
#include <string>

namespace cacc::data {

/// Throws one line naming `path` when the preprocess, window_lead or operating_point attribute is
/// malformed.
inline void check_model_metadata(const std::map<std::string, std::string>& metadata,
                                 const std::string& path) {
  dsp::preprocess_of(metadata, path);
  window_spec_of(metadata, path);
  rt::operating_point_of(metadata, path);
}

} // namespace cacc::data
