#pragma once
/// \file
/// A compact dataset of preprocessed network inputs in one HDF5 file (docs/dataset-format.md),
/// for training without decoding images: /x float32 [N, H, W, C], /y uint8 [N], and per window
/// /joint, /ms, /log, /split (0 Train, 1 Test, 2 Predict), /group (the unit of grouped CV).
#include "cacc/core/error.hpp"
#include "cacc/core/shape.hpp"
#include "cacc/data/windows.hpp"
#include "cacc/io/atomic.hpp"
#include "cacc/io/hdf5.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

namespace cacc::data {

struct TensorDataset {
  std::vector<std::string> class_names;
  std::string representation = "thesis"; ///< how windows became tensors
  std::string preprocess;                ///< its parameters, as text
  int window_lead = 50; ///< ms of each window before its decision point (50: centred, the thesis)
  double sample_rate_hz = 1000;     ///< the logs' rate: a window is 100 ms of it
  std::vector<std::string> sources; ///< the logs, in /log order
  /// Whole-arm windows: the log joint ids of a window's rows, in order (empty: one joint a
  /// window; `joint` says which).
  std::vector<int> arm_joint_ids;
  DynShape shape; ///< per sample
  std::vector<float> x;
  std::vector<std::uint8_t> y, split;
  std::vector<std::int32_t> joint, log;
  std::vector<std::int64_t> ms, group;

  std::size_t size() const noexcept { return y.size(); }

  /// The samples of one split (0 Train, 1 Test, 2 Predict): inputs, labels and groups.
  struct Part {
    std::vector<float> x;
    std::vector<std::uint8_t> y;
    std::vector<std::int64_t> group;
    std::vector<std::int32_t> joint;
  };
  Part select(std::uint8_t which) const {
    Part p;
    const std::size_t per = shape.size();
    for (std::size_t i = 0; i < size(); ++i)
      if (split[i] == which) {
        p.x.insert(p.x.end(), x.begin() + std::ptrdiff_t(i * per),
                   x.begin() + std::ptrdiff_t((i + 1) * per));
        p.y.push_back(y[i]);
        p.group.push_back(group[i]);
        p.joint.push_back(joint[i]);
      }
    return p;
  }
};

inline constexpr const char* tensor_dataset_format = "cacc-tensor-dataset";

inline void write_tensor_dataset(const std::string& path, const TensorDataset& d) {
  const std::size_t n = d.size();
  if (d.x.size() != n * d.shape.size() || d.split.size() != n || d.joint.size() != n ||
      d.log.size() != n || d.ms.size() != n || d.group.size() != n)
    throw Error(path + ": dataset columns of different lengths");
  io::write_atomically(path, [&](const std::string& tmp) {
    h5::File f = h5::File::create(tmp);
    const hid_t r = f.id();
    h5::write_string_attr(r, "format", tensor_dataset_format, path);
    h5::write_numeric_attrs<std::int64_t>(r, "version", {1}, true, path);
    h5::write_string_attrs(r, "classes", d.class_names, false, path);
    h5::write_string_attr(r, "representation", d.representation, path);
    h5::write_string_attr(r, "preprocess", d.preprocess, path);
    h5::write_numeric_attrs<std::int64_t>(r, "window_lead", {d.window_lead}, true, path);
    h5::write_numeric_attrs<double>(r, "sample_rate_hz", {d.sample_rate_hz}, true, path);
    if (!d.sources.empty()) h5::write_string_attrs(r, "sources", d.sources, false, path);
    if (!d.arm_joint_ids.empty())
      h5::write_numeric_attrs<std::int64_t>(
          r, "arm_joint_ids",
          std::vector<std::int64_t>(d.arm_joint_ids.begin(), d.arm_joint_ids.end()), false, path);
    h5::write_array<float>(
        r, "x", {n, std::size_t(d.shape.h), std::size_t(d.shape.w), std::size_t(d.shape.c)},
        d.x.data(), path, 256);
    h5::write_array<std::uint8_t>(r, "y", {n}, d.y.data(), path);
    h5::write_array<std::uint8_t>(r, "split", {n}, d.split.data(), path);
    std::vector<std::int64_t> j(d.joint.begin(), d.joint.end()), l(d.log.begin(), d.log.end());
    h5::write_array<std::int64_t>(r, "joint", {n}, j.data(), path);
    h5::write_array<std::int64_t>(r, "log", {n}, l.data(), path);
    h5::write_array<std::int64_t>(r, "ms", {n}, d.ms.data(), path);
    h5::write_array<std::int64_t>(r, "group", {n}, d.group.data(), path);
    f.close();
  });
}

inline TensorDataset read_tensor_dataset(const std::string& path) {
  h5::File f = h5::File::open(path);
  const hid_t r = f.id();
  if (!h5::has_attr(r, "format") ||
      h5::read_string_attr(r, "format", path) != tensor_dataset_format)
    throw Error(path + ": not a cacc tensor dataset");
  // Version 1 is the only layout there is; a later one would be read wrongly, not refused.
  if (!h5::has_attr(r, "version"))
    throw Error(path + ": the tensor dataset has no version attribute");
  if (const auto v = h5::read_numeric_attrs<std::int64_t>(r, "version", path);
      v.size() != 1 || v[0] != 1)
    throw Error(path + ": tensor dataset version " + std::to_string(v.empty() ? 0 : v[0]) +
                ", this cacc reads version 1");
  TensorDataset d;
  d.class_names = h5::read_string_attrs(r, "classes", path);
  d.representation = h5::read_string_attr(r, "representation", path);
  d.preprocess = h5::read_string_attr(r, "preprocess", path);
  if (h5::has_attr(r, "sample_rate_hz")) {
    const auto rate = h5::read_numeric_attrs<double>(r, "sample_rate_hz", path);
    if (rate.size() != 1) throw Error(path + ": sample_rate_hz is not one number");
    if (window_period_ms(rate[0]) == 0)
      throw Error(no_window_rate(path + ": sample_rate_hz " + number_str(rate[0])));
    d.sample_rate_hz = rate[0];
  }
  if (h5::has_attr(r, "window_lead")) {
    const auto lead = h5::read_numeric_attrs<std::int64_t>(r, "window_lead", path);
    if (lead.size() != 1 || lead[0] < 0 || lead[0] >= window_ms)
      throw Error(path + ": window_lead " + (lead.empty() ? "?" : std::to_string(lead[0])) +
                  " is not in [0, " + std::to_string(window_ms) + ")");
    window_spec_at(d.sample_rate_hz, lead[0], path); // a whole number of samples
    d.window_lead = int(lead[0]);
  }
  if (d.class_names.size() < 2) throw Error(path + ": a dataset needs at least two class names");
  if (h5::has_attr(r, "sources")) d.sources = h5::read_string_attrs(r, "sources", path);
  if (h5::has_attr(r, "arm_joint_ids"))
    for (const auto id : h5::read_numeric_attrs<std::int64_t>(r, "arm_joint_ids", path)) {
      if (id < 0 || id > 1000000)
        throw Error(path + ": arm_joint_ids: joint id " + std::to_string(id) +
                    " is not in 0..1000000");
      if (std::find(d.arm_joint_ids.begin(), d.arm_joint_ids.end(), int(id)) !=
          d.arm_joint_ids.end())
        throw Error(path + ": arm_joint_ids: joint id " + std::to_string(id) + " appears twice");
      d.arm_joint_ids.push_back(int(id));
    }
  auto x = h5::read_array<float>(r, "x", path);
  if (x.dims.size() != 4 || x.dims[1] == 0 || x.dims[2] == 0 || x.dims[3] == 0)
    throw Error(path + ": /x must be [N, H, W, C] with H, W, C > 0");
  d.shape = DynShape{int(x.dims[1]), int(x.dims[2]), int(x.dims[3])};
  d.x = std::move(x.data);
  const std::size_t n = x.dims[0];
  auto column = [&](const char* name) {
    auto a = h5::read_array<std::int64_t>(r, name, path);
    if (a.dims.size() != 1 || a.dims[0] != n)
      throw Error(path + ": /" + std::string(name) + " must have one entry per sample");
    return a.data;
  };
  for (auto v : column("y")) {
    if (v < 0 || std::size_t(v) >= d.class_names.size())
      throw Error(path + ": label " + std::to_string(v) + " is not one of the " +
                  std::to_string(d.class_names.size()) + " classes");
    d.y.push_back(std::uint8_t(v));
  }
  for (auto v : column("split")) {
    if (v < 0 || v > 2)
      throw Error(path + ": split value " + std::to_string(v) +
                  " is not 0 (Train), 1 (Test) or 2 (Predict)");
    d.split.push_back(std::uint8_t(v));
  }
  for (auto v : column("joint")) d.joint.push_back(std::int32_t(v));
  for (auto v : column("log")) d.log.push_back(std::int32_t(v));
  d.ms = column("ms");
  d.group = column("group");
  for (float v : d.x)
    if (!std::isfinite(v)) throw Error(path + ": /x contains a non-finite value");
  return d;
}

} // namespace cacc::data
