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

/// Throws one line naming `path` when its metadata describes other inputs than `first`'s (the
/// model at `first_path`): another representation, preprocessing, rate or window lead. Networks
/// of one ensemble must see the same windows.
inline void check_same_inputs(const std::map<std::string, std::string>& first,
                              const std::string& first_path,
                              const std::map<std::string, std::string>& metadata,
                              const std::string& path) {
  auto differ = [&](const std::string& what, const std::string& a, const std::string& b) {
    if (a != b)
      throw Error(path + ": its " + what + " is " + b + ", " + first_path + "'s " + a +
                  ": an ensemble's networks must see the same windows");
  };
  differ("representation", dsp::representation_of(first), dsp::representation_of(metadata));
  differ("preprocessing", dsp::to_string(dsp::preprocess_of(first, first_path)),
         dsp::to_string(dsp::preprocess_of(metadata, path)));
  const WindowSpec a = window_spec_of(first, first_path), b = window_spec_of(metadata, path);
  differ("window",
         std::to_string(a.length) + " samples, lead " + std::to_string(a.lead_ms()) + " ms, " +
             rate_str(a.rate_hz()),
         std::to_string(b.length) + " samples, lead " + std::to_string(b.lead_ms()) + " ms, " +
             rate_str(b.rate_hz()));
}

} // namespace cacc::data
