#pragma once
/// \file
/// A search's candidate network, typed: its family and shape, and the C++ type that names it
/// (cacc/codegen/candidate_header.hpp writes the header cacc-tune compiles a trial trainer from).
/// This is the one place that knows the families' template parameters (cacc/models/thesis.hpp,
/// cacc/models/profile.hpp).
#include "cacc/core/error.hpp"
#include "cacc/tune/space.hpp"

#include <algorithm>
#include <string>

namespace cacc::tune {

enum class Family { thesis, profile };

struct CandidateShape {
  Family family = Family::thesis;
  int filters = 0; ///< per conv layer; thesis 0: ThesisNet's 32, 64, 128
  int units = 128; ///< of the hidden dense layer
  int classes = 3;

  /// The shape parameters of a configuration (Space::shape_of): family, filters and units, each
  /// family's defaults for what it leaves out (ThesisNet's; ProfileNet's 32 filters and units).
  static CandidateShape of(const Config& shape, int classes) {
    CandidateShape s;
    const std::string f = shape.value("family", "thesis");
    if (f != "thesis" && f != "profile") throw Error("\"" + f + "\" is not a family");
    s.family = f == "profile" ? Family::profile : Family::thesis;
    s.filters = shape.value("filters", s.family == Family::profile ? 32 : 0);
    s.units = shape.value("units", s.family == Family::profile ? 32 : 128);
    s.classes = classes;
    if (s.filters < 0 || s.units < 1 || classes < 2)
      throw Error("a candidate needs filters >= 0, units >= 1 and at least 2 classes");
    return s;
  }

  /// The network's C++ type: ThesisFamily<F, F, F, U, classes> (ThesisNet's 32, 64, 128 for
  /// filters 0) or ProfileFamily<profile_bins, 2, F / 2, F, U, classes>.
  std::string type() const {
    const std::string F = std::to_string(filters), U = std::to_string(units),
                      K = std::to_string(classes);
    if (family == Family::profile)
      return "cacc::models::ProfileFamily<cacc::models::profile_bins, 2, " +
             std::to_string(std::max(1, filters / 2)) + ", " + F + ", " + U + ", " + K + ">";
    return "cacc::models::ThesisFamily<" + (filters > 0 ? F + ", " + F + ", " + F : "32, 64, 128") +
           ", " + U + ", " + K + ">";
  }

  /// The header that defines the type (relative to include/).
  const char* model_header() const {
    return family == Family::profile ? "cacc/models/profile.hpp" : "cacc/models/thesis.hpp";
  }
};

} // namespace cacc::tune
