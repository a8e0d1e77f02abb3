#pragma once
/// \file
/// The model file (docs/model-format.md): HDF5, Keras-layout float32 arrays, one group per layer,
/// checked against the compiled topology at load so a mismatch fails loudly and names both sides.
#include "cacc/core/error.hpp"
#include "cacc/core/topology.hpp"
#include "cacc/core/version.hpp"
#include "cacc/core/weights.hpp"
#include "cacc/io/atomic.hpp"
#include "cacc/io/hdf5.hpp"

#include <cstdio>
#include <map>
#include <span>
#include <string>
#include <utility>
#include <vector>

namespace cacc::io {

inline constexpr const char* model_format = "cacc-model";
inline constexpr int model_version = 1;

/// Root attributes of a model file.
struct ModelInfo {
  std::string topology;
  std::vector<std::string> classes;
  DynShape input_shape;
  std::map<std::string, std::string> metadata; ///< every other string attribute of the root
  int ensemble = 1; ///< how many networks the file holds (their probabilities are averaged)
};

/// The most networks one model file holds (an ensemble, docs/model-format.md).
inline constexpr int max_ensemble = 64;

/// A loaded model: what the file says about itself, and its weights. An ensemble (several
/// networks of one topology whose class probabilities are averaged) holds its first member in
/// `weights` and the others in `others`.
struct Model {
  ModelInfo info;
  Weights weights;
  std::vector<Weights> others; ///< members 2.. of an ensemble; empty: one network

  int members() const noexcept { return 1 + int(others.size()); }
  /// Every member's weights, the first one first.
  std::vector<Weights> all() const {
    std::vector<Weights> v{weights};
    v.insert(v.end(), others.begin(), others.end());
    return v;
  }
};

/// The group that holds ensemble member i's layers (0: the root's "layers").
inline std::string member_group(int i) {
  if (i == 0) return "layers";
  char b[32];
  std::snprintf(b, sizeof b, "members/%02d/layers", i);
  return b;
}

namespace detail {

/// The root's `ensemble` attribute: how many networks the file holds (1 when absent).
inline int ensemble_size(hid_t root, const std::string& where) {
  if (!h5::has_attr(root, "ensemble")) return 1;
  const auto k = h5::read_numeric_attrs<std::int64_t>(root, "ensemble", where);
  if (k.size() != 1 || k[0] < 1 || k[0] > max_ensemble)
    throw Error(where + ": ensemble must be one integer in 1.." + std::to_string(max_ensemble) +
                " (the number of networks in the file)");
  return int(k[0]);
}

inline ModelInfo read_info(const h5::File& f) {
  const std::string& where = f.path();
  const hid_t root = f.id();
  if (!h5::has_attr(root, "format"))
    throw Error(where + ": not a cacc model file (no 'format' attribute)");
  const std::string format = h5::read_string_attr(root, "format", where);
  if (format != model_format)
    throw Error(where + ": not a cacc model file (format '" + format + "')");
  const auto version = h5::read_numeric_attrs<std::int64_t>(root, "version", where);
  if (version.size() != 1 || version[0] != model_version)
    throw Error(where + ": unsupported model format version " +
                (version.empty() ? std::string("?") : std::to_string(version[0])) +
                " (this build reads version " + std::to_string(model_version) + ")");
  ModelInfo info;
  info.topology = h5::read_string_attr(root, "topology", where);
  info.classes = h5::read_string_attrs(root, "classes", where);
  const auto shape = h5::read_numeric_attrs<std::int64_t>(root, "input_shape", where);
  if (shape.size() != 3) throw Error(where + ": input_shape must hold 3 values (H, W, C)");
  info.input_shape = DynShape{int(shape[0]), int(shape[1]), int(shape[2])};
  info.ensemble = ensemble_size(root, where);
  H5Aiterate2(
      root, H5_INDEX_NAME, H5_ITER_NATIVE, nullptr,
      [](hid_t loc, const char* name, const H5A_info_t*, void* data) -> herr_t {
        const std::string n = name;
        if (n == "format" || n == "topology" || n == "classes") return 0;
        h5::Handle a(H5Aopen(loc, name, H5P_DEFAULT), H5Aclose);
        h5::Handle t(H5Aget_type(a.get()), H5Tclose);
        if (H5Tget_class(t.get()) != H5T_STRING) return 0;
        try {
          static_cast<ModelInfo*>(data)->metadata[n] = h5::read_string_attr(loc, n, "");
        } catch (const Error&) { // string arrays are not metadata
        }
        return 0;
      },
      &info);
  return info;
}

/// "layer 3: found 'x', expected 'y'" for the first differing ';'-separated piece.
inline std::string first_difference(const std::string& found, const std::string& expected) {
  auto split = [](const std::string& s) {
    std::vector<std::string> v;
    std::size_t p = 0;
    while (true) {
      auto q = s.find(';', p);
      v.push_back(s.substr(p, q == std::string::npos ? std::string::npos : q - p));
      if (q == std::string::npos) break;
      p = q + 1;
    }
    return v;
  };
  auto a = split(found), b = split(expected);
  for (std::size_t i = 0; i < std::max(a.size(), b.size()); ++i) {
    const std::string x = i < a.size() ? a[i] : "(end)", y = i < b.size() ? b[i] : "(end)";
    if (x != y)
      return (i == 0 ? std::string("input") : "layer " + std::to_string(i - 1)) + ": found '" + x +
             "', expected '" + y + "'";
  }
  return "";
}

} // namespace detail

/// Reads only the root attributes (to pick a compiled network, or to report).
namespace detail {

/// One network's layers from `group` ("layers", or an ensemble member's), checked against the
/// compiled topology.
inline Weights read_layers(hid_t file, const std::string& group, const Topology& expected,
                           const std::string& where) {
  Weights w;
  h5::Handle layers = h5::open_group(file, group, where);
  w.layers.resize(expected.layers.size());
  for (std::size_t i = 0; i < expected.layers.size(); ++i) {
    const auto& desc = expected.layers[i];
    const std::string gname = expected.group_name(i);
    const std::string gwhere =
        where + ": layer " + (group == "layers" ? gname : group + "/" + gname);
    h5::Handle g = h5::open_group(layers.get(), gname, where + ": /" + group);
    if (!desc.activation.empty()) {
      const std::string act = h5::has_attr(g.get(), "activation")
                                  ? h5::read_string_attr(g.get(), "activation", gwhere)
                                  : std::string("linear");
      if (act != desc.activation)
        throw Error(gwhere + ": activation is '" + act + "', expected '" + desc.activation + "'");
    }
    auto& lw = w.layers[i];
    for (const auto& spec : desc.params) {
      auto a = h5::read_array<float>(g.get(), spec.name, gwhere);
      if (a.dims != spec.dims)
        throw Error(gwhere + ": " + spec.name + " has shape " + h5::dims_str(a.dims) +
                    ", expected " + h5::dims_str(spec.dims));
      lw.arrays.push_back(std::move(a.data));
    }
    if (desc.kind == "batchnorm") {
      const auto eps = h5::read_numeric_attrs<double>(g.get(), "epsilon", gwhere);
      if (eps.size() != 1) throw Error(gwhere + ": epsilon must be a single number");
      lw.epsilon = eps[0];
    }
  }
  try {
    w.check(expected);
  } catch (const Error& e) {
    throw Error(where + (group == "layers" ? "" : " (" + group + ")") + ": " + e.what());
  }
  return w;
}

} // namespace detail

inline ModelInfo read_model_info(const std::string& path) {
  return detail::read_info(h5::File::open(path));
}

namespace detail {

/// The rest of load_model once the root attributes are read.
inline Model load_checked(const h5::File& f, ModelInfo info, const Topology& expected) {
  const std::string& where = f.path();
  Model m;
  m.info = std::move(info);
  const std::string want = expected.str();
  if (m.info.topology != want)
    throw Error(where + ": model topology does not match the compiled network (" +
                detail::first_difference(m.info.topology, want) + ")");
  if (!(m.info.input_shape == expected.input))
    throw Error(where + ": input_shape is " + m.info.input_shape.str() + ", expected " +
                expected.input.str());
  const std::size_t outputs = expected.output().size();
  if (m.info.classes.size() != outputs)
    throw Error(where + ": " + std::to_string(m.info.classes.size()) +
                " class names for a network with " + std::to_string(outputs) + " outputs");
  m.weights = detail::read_layers(f.id(), "layers", expected, where);
  for (int i = 1; i < m.info.ensemble; ++i)
    m.others.push_back(detail::read_layers(f.id(), member_group(i), expected, where));
  return m;
}

} // namespace detail

/// Loads a model and checks it against the compiled topology: format, version, topology string,
/// input shape, class count, every layer's group, attributes and array shapes, finite values.
inline Model load_model(const std::string& path, const Topology& expected) {
  h5::File f = h5::File::open(path);
  return detail::load_checked(f, detail::read_info(f), expected);
}

/// Loads a model into the topology `pick(info)` returns for its root attributes (a registry's
/// choice among compiled networks; it throws when none fits), checked as load_model checks: the
/// file is opened once.
template <class Pick>
Model load_model_for(const std::string& path, Pick&& pick) {
  h5::File f = h5::File::open(path);
  ModelInfo info = detail::read_info(f);
  const Topology& expected = pick(std::as_const(info));
  return detail::load_checked(f, std::move(info), expected);
}

/// Writes every layer's group (datasets and attributes) under `group` of an open file.
inline void write_layers(hid_t loc, const std::string& group, const Topology& t, const Weights& w,
                         const std::string& where) {
  for (std::size_t i = 0; i < t.layers.size(); ++i) {
    const auto& desc = t.layers[i];
    h5::Handle g = h5::create_group(loc, group + "/" + t.group_name(i), where);
    if (!desc.activation.empty())
      h5::write_string_attr(g.get(), "activation", desc.activation, where);
    for (std::size_t k = 0; k < desc.params.size(); ++k)
      h5::write_array<float>(g.get(), desc.params[k].name, desc.params[k].dims,
                             w.layers[i].arrays[k].data(), where);
    if (desc.kind == "batchnorm")
      h5::write_numeric_attrs<double>(g.get(), "epsilon", {w.layers[i].epsilon}, true, where);
  }
}

/// Writes a model atomically (a temporary file renamed into place): one network, or an ensemble
/// of `members` networks of topology t (their probabilities are averaged by whoever runs it).
inline void save_model(const std::string& path, const Topology& t, std::span<const Weights> members,
                       const std::vector<std::string>& classes,
                       const std::map<std::string, std::string>& metadata = {}) {
  if (members.empty() || int(members.size()) > max_ensemble)
    throw Error(path + ": a model holds 1 to " + std::to_string(max_ensemble) + " networks, not " +
                std::to_string(members.size()));
  for (const auto& w : members) w.check(t);
  if (classes.size() != t.output().size())
    throw Error(path + ": " + std::to_string(classes.size()) + " class names for " +
                std::to_string(t.output().size()) + " outputs");
  write_atomically(path, [&](const std::string& tmp) {
    h5::File f = h5::File::create(tmp);
    const hid_t root = f.id();
    h5::write_string_attr(root, "format", model_format, path);
    h5::write_numeric_attrs<std::int64_t>(root, "version", {model_version}, true, path);
    h5::write_string_attr(root, "topology", t.str(), path);
    h5::write_string_attrs(root, "classes", classes, false, path);
    h5::write_numeric_attrs<std::int64_t>(root, "input_shape", {t.input.h, t.input.w, t.input.c},
                                          false, path);
    h5::write_string_attr(root, "cacc_version", cacc::version, path);
    if (members.size() > 1)
      h5::write_numeric_attrs<std::int64_t>(root, "ensemble", {std::int64_t(members.size())}, true,
                                            path);
    for (const auto& [k, v] : metadata)
      if (k != "cacc_version") h5::write_string_attr(root, k, v, path);
    for (std::size_t i = 0; i < members.size(); ++i)
      write_layers(root, member_group(int(i)), t, members[i], path);
    f.close();
  });
}

/// One network.
inline void save_model(const std::string& path, const Topology& t, const Weights& w,
                       const std::vector<std::string>& classes,
                       const std::map<std::string, std::string>& metadata = {}) {
  save_model(path, t, std::span<const Weights>(&w, 1), classes, metadata);
}

/// A loaded model as it was (every member), with other metadata.
inline void save_model(const std::string& path, const Topology& t, const Model& m,
                       const std::map<std::string, std::string>& metadata) {
  const auto members = m.all();
  save_model(path, t, std::span<const Weights>(members), m.info.classes, metadata);
}

} // namespace cacc::io
