#pragma once
/// \file
/// Accuracy, the confusion matrix and a classification report laid out exactly as scikit-learn's
/// `classification_report` prints it (precision, recall, f1-score and support per class; accuracy;
/// macro and weighted averages; 0 where a ratio is undefined, as zero_division=0).
#include "cacc/core/error.hpp"

#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <string>
#include <vector>

namespace cacc::train {

struct Confusion {
  std::size_t classes = 0;
  std::vector<std::size_t> m; ///< m[true * classes + predicted]

  Confusion(std::size_t k, const std::uint8_t* y_true, const std::uint8_t* y_pred, std::size_t n)
      : classes(k), m(k * k, 0) {
    for (std::size_t i = 0; i < n; ++i) {
      if (y_true[i] >= k || y_pred[i] >= k) throw Error("class id out of range in metrics");
      ++m[std::size_t(y_true[i]) * k + y_pred[i]];
    }
  }
  std::size_t at(std::size_t t, std::size_t p) const { return m[t * classes + p]; }
  std::size_t total() const {
    std::size_t s = 0;
    for (auto v : m) s += v;
    return s;
  }
  double accuracy() const {
    std::size_t d = 0;
    for (std::size_t c = 0; c < classes; ++c) d += at(c, c);
    return total() ? double(d) / double(total()) : 0.0;
  }
  std::size_t support(std::size_t c) const {
    std::size_t s = 0;
    for (std::size_t p = 0; p < classes; ++p) s += at(c, p);
    return s;
  }
  std::size_t predicted(std::size_t c) const {
    std::size_t s = 0;
    for (std::size_t t = 0; t < classes; ++t) s += at(t, c);
    return s;
  }
  double precision(std::size_t c) const {
    return predicted(c) ? double(at(c, c)) / double(predicted(c)) : 0.0;
  }
  double recall(std::size_t c) const {
    return support(c) ? double(at(c, c)) / double(support(c)) : 0.0;
  }
  double f1(std::size_t c) const {
    const double p = precision(c), r = recall(c);
    return p + r > 0 ? 2 * p * r / (p + r) : 0.0;
  }
};

/// scikit-learn's classification_report text for these names (one per class), `digits` places.
inline std::string classification_report(const Confusion& cm, const std::vector<std::string>& names,
                                         int digits = 2) {
  if (names.size() != cm.classes) throw Error("one class name per class needed");
  std::size_t width = std::string("weighted avg").size();
  for (const auto& n : names) width = std::max(width, n.size());
  auto fmt = [](const char* f, auto... a) {
    char buf[256];
    std::snprintf(buf, sizeof buf, f, a...);
    return std::string(buf);
  };
  const int w = int(width);
  std::string r = fmt("%*s ", w, "") +
                  fmt(" %9s %9s %9s %9s", "precision", "recall", "f1-score", "support") + "\n\n";
  auto row = [&](const std::string& name, double p, double rc, double f, std::size_t s) {
    return fmt("%*s ", w, name.c_str()) +
           fmt(" %9.*f %9.*f %9.*f %9zu\n", digits, p, digits, rc, digits, f, s);
  };
  const std::size_t total = cm.total();
  double mp = 0, mr = 0, mf = 0, wp = 0, wr = 0, wf = 0;
  for (std::size_t c = 0; c < cm.classes; ++c) {
    r += row(names[c], cm.precision(c), cm.recall(c), cm.f1(c), cm.support(c));
    mp += cm.precision(c), mr += cm.recall(c), mf += cm.f1(c);
    const double s = double(cm.support(c));
    wp += cm.precision(c) * s, wr += cm.recall(c) * s, wf += cm.f1(c) * s;
  }
  const double k = double(cm.classes), t = total ? double(total) : 1.0;
  r += "\n" + fmt("%*s ", w, "accuracy") +
       fmt(" %9s %9s %9.*f %9zu\n", "", "", digits, cm.accuracy(), total);
  r += row("macro avg", mp / k, mr / k, mf / k, total);
  r += row("weighted avg", wp / t, wr / t, wf / t, total);
  return r;
}

/// The confusion matrix as text: rows true class, columns predicted.
inline std::string confusion_text(const Confusion& cm, const std::vector<std::string>& names) {
  std::size_t width = 4;
  for (const auto& n : names) width = std::max(width, n.size());
  std::string r = std::string(width + 2, ' ');
  char buf[128];
  for (const auto& n : names)
    std::snprintf(buf, sizeof buf, " %*s", int(std::max<std::size_t>(n.size(), 6)), n.c_str()),
        r += buf;
  r += "   <- predicted\n";
  for (std::size_t t = 0; t < cm.classes; ++t) {
    std::snprintf(buf, sizeof buf, "%*s  ", int(width), names[t].c_str());
    r += buf;
    for (std::size_t p = 0; p < cm.classes; ++p)
      std::snprintf(buf, sizeof buf, " %*zu", int(std::max<std::size_t>(names[p].size(), 6)),
                    cm.at(t, p)),
          r += buf;
    r += "\n";
  }
  return r;
}

} // namespace cacc::train
