#pragma once
// Structure-aware fuzzing of cacc's HDF5 readers: a valid template file (a seed written by cacc
// or h5py) is copied and edited through HDF5's own API by choices the fuzzer's bytes make -
// datasets and attributes deleted, replaced by others of any rank, shape, type and value (NaN,
// infinities, extreme integers, huge claimed sizes written as unallocated chunked datasets),
// attributes the readers look for added anywhere. The file stays valid HDF5, so the run tests
// cacc's checks of what a file says, not HDF5's parser (raw-byte mutations mostly test
// HDF5 1.10's own reader; docs/reliability.md says what they found there).
#include <fuzzer/FuzzedDataProvider.h>
#include <hdf5.h>

#include <cmath>
#include <cstdint>
#include <filesystem>
#include <limits>
#include <string>
#include <vector>

namespace cacc::fuzz {

namespace detail {
struct Object {
  std::string path;
  bool dataset;
};
#if H5_VERSION_GE(1, 12, 0)
using ObjectInfo = H5O_info2_t;
#else
using ObjectInfo = H5O_info_t;
#endif
inline herr_t collect(hid_t, const char* name, const ObjectInfo* info, void* out) {
  auto& v = *static_cast<std::vector<Object>*>(out);
  if (info->type == H5O_TYPE_DATASET) v.push_back({std::string("/") + name, true});
  if (info->type == H5O_TYPE_GROUP)
    v.push_back({name[0] == '.' ? "/" : "/" + std::string(name), false});
  return 0;
}
inline herr_t collect_attr(hid_t, const char* name, const H5A_info_t*, void* out) {
  static_cast<std::vector<std::string>*>(out)->push_back(name);
  return 0;
}

/// Every group and dataset of the file, the root included.
inline void visit(hid_t f, std::vector<Object>& out) {
#if H5_VERSION_GE(1, 12, 0)
  H5Ovisit3(f, H5_INDEX_NAME, H5_ITER_NATIVE, collect, &out, H5O_INFO_BASIC);
#else
  H5Ovisit2(f, H5_INDEX_NAME, H5_ITER_NATIVE, collect, &out, H5O_INFO_BASIC);
#endif
}

/// A value a reader may choke on, or an ordinary one.
inline double any_real(FuzzedDataProvider& in) {
  static constexpr double special[] = {0.0,
                                       -0.0,
                                       1.0,
                                       -1.0,
                                       0.5,
                                       1e-300,
                                       -1e300,
                                       1e300,
                                       3e38,
                                       std::numeric_limits<double>::quiet_NaN(),
                                       std::numeric_limits<double>::infinity(),
                                       -std::numeric_limits<double>::infinity()};
  return in.ConsumeBool() ? in.PickValueInArray(special)
                          : in.ConsumeFloatingPointInRange<double>(-1e4, 1e4);
}
inline std::int64_t any_integer(FuzzedDataProvider& in) {
  static constexpr std::int64_t special[] = {0,
                                             1,
                                             -1,
                                             2,
                                             3,
                                             7,
                                             11,
                                             50,
                                             99,
                                             100,
                                             129,
                                             255,
                                             256,
                                             1 << 20,
                                             std::numeric_limits<std::int32_t>::max(),
                                             std::numeric_limits<std::int64_t>::min(),
                                             std::numeric_limits<std::int64_t>::max()};
  return in.ConsumeBool() ? in.PickValueInArray(special) : in.ConsumeIntegral<std::int64_t>();
}

/// The attribute and dataset names cacc's readers look for (model, log, tensor dataset).
inline const char* known_name(FuzzedDataProvider& in) {
  static constexpr const char* names[] = {"format",
                                          "version",
                                          "topology",
                                          "input_shape",
                                          "classes",
                                          "preprocess",
                                          "representation",
                                          "window_lead",
                                          "epsilon",
                                          "activation",
                                          "joint_ids",
                                          "joint_names",
                                          "sample_rate_hz",
                                          "unit",
                                          "sources",
                                          "cacc_version",
                                          "x",
                                          "y",
                                          "split",
                                          "joint",
                                          "log",
                                          "ms",
                                          "group",
                                          "tau_ext",
                                          "time_ms",
                                          "label",
                                          "joint_label",
                                          "q",
                                          "qd",
                                          "events",
                                          "kernel",
                                          "bias",
                                          "gamma",
                                          "beta",
                                          "moving_mean",
                                          "moving_variance"};
  return in.PickValueInArray(names);
}

inline hid_t any_type(FuzzedDataProvider& in) {
  static const hid_t types[] = {H5T_NATIVE_UINT8, H5T_NATIVE_INT32, H5T_NATIVE_INT64,
                                H5T_NATIVE_FLOAT, H5T_NATIVE_DOUBLE};
  return in.PickValueInArray(types);
}

inline hid_t string_type(bool variable, std::size_t size) {
  const hid_t t = H5Tcopy(H5T_C_S1);
  H5Tset_size(t, variable ? H5T_VARIABLE : size);
  return t;
}

/// Writes an attribute `name` on `obj`: numbers of any type or strings, 0..8 of them.
inline void write_attr(hid_t obj, const std::string& name, FuzzedDataProvider& in) {
  H5Adelete(obj, name.c_str());
  const hsize_t n = in.ConsumeIntegralInRange<hsize_t>(0, 8);
  const bool scalar = n == 1 && in.ConsumeBool();
  const hid_t space = scalar ? H5Screate(H5S_SCALAR) : H5Screate_simple(1, &n, nullptr);
  if (in.ConsumeBool()) { // strings
    std::vector<std::string> s(n);
    std::vector<const char*> p(n);
    for (hsize_t i = 0; i < n; ++i) s[i] = in.ConsumeRandomLengthString(40), p[i] = s[i].c_str();
    const hid_t t = string_type(true, 0);
    const hid_t a = H5Acreate2(obj, name.c_str(), t, space, H5P_DEFAULT, H5P_DEFAULT);
    if (a >= 0) H5Awrite(a, t, p.data()), H5Aclose(a);
    H5Tclose(t);
  } else {
    const hid_t t = any_type(in);
    std::vector<double> v(n);
    for (auto& x : v) x = in.ConsumeBool() ? double(any_integer(in)) : any_real(in);
    const hid_t a = H5Acreate2(obj, name.c_str(), t, space, H5P_DEFAULT, H5P_DEFAULT);
    if (a >= 0) H5Awrite(a, H5T_NATIVE_DOUBLE, v.data()), H5Aclose(a);
  }
  H5Sclose(space);
}

/// Replaces dataset `path` by one of any rank (0..4), shape and type: small ones written with
/// values, a huge one (2^20..2^40 rows) left unallocated in chunks, as a crafted header claims.
inline void write_dataset(hid_t file, const std::string& path, FuzzedDataProvider& in) {
  H5Ldelete(file, path.c_str(), H5P_DEFAULT);
  const int rank = in.ConsumeIntegralInRange(0, 4);
  std::vector<hsize_t> dims(static_cast<std::size_t>(rank));
  for (auto& d : dims) d = in.ConsumeIntegralInRange<hsize_t>(0, 12);
  const bool huge = rank > 0 && in.ConsumeIntegralInRange(0, 7) == 0;
  if (huge) dims[0] = hsize_t(1) << in.ConsumeIntegralInRange(20, 40);
  const hid_t space = rank ? H5Screate_simple(rank, dims.data(), nullptr) : H5Screate(H5S_SCALAR);
  const hid_t t = any_type(in);
  const hid_t dcpl = H5Pcreate(H5P_DATASET_CREATE);
  if (huge) {
    std::vector<hsize_t> chunk(dims.size(), 1);
    H5Pset_chunk(dcpl, rank, chunk.data());
  }
  const hid_t ds = H5Dcreate2(file, path.c_str(), t, space, H5P_DEFAULT, dcpl, H5P_DEFAULT);
  if (ds >= 0) {
    if (!huge) {
      hsize_t n = 1;
      for (auto d : dims) n *= d;
      std::vector<double> v(n);
      const bool integers = in.ConsumeBool();
      for (auto& x : v) x = integers ? double(in.ConsumeIntegralInRange(-2, 300)) : any_real(in);
      if (n) H5Dwrite(ds, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data());
    }
    H5Dclose(ds);
  }
  H5Pclose(dcpl);
  H5Sclose(space);
}
} // namespace detail

/// Copies `templ` to `out` and applies up to 6 edits the input chooses. False if HDF5 could not
/// open the copy (nothing to test then).
inline bool edit_copy(const std::string& templ, const std::string& out, FuzzedDataProvider& in) {
  std::filesystem::copy_file(templ, out, std::filesystem::copy_options::overwrite_existing);
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  const hid_t f = H5Fopen(out.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
  if (f < 0) return false;
  std::vector<detail::Object> objects;
  detail::visit(f, objects);
  const int edits = in.ConsumeIntegralInRange(1, 6);
  for (int e = 0; e < edits && !objects.empty() && in.remaining_bytes() > 0; ++e) {
    const detail::Object o = objects[in.ConsumeIntegralInRange<std::size_t>(0, objects.size() - 1)];
    const hid_t obj = H5Oopen(f, o.path.c_str(), H5P_DEFAULT);
    if (obj < 0) continue;
    std::vector<std::string> attrs;
    H5Aiterate2(obj, H5_INDEX_NAME, H5_ITER_NATIVE, nullptr, detail::collect_attr, &attrs);
    switch (in.ConsumeIntegralInRange(0, 4)) {
    case 0: // drop an attribute
      if (!attrs.empty())
        H5Adelete(obj, attrs[in.ConsumeIntegralInRange<std::size_t>(0, attrs.size() - 1)].c_str());
      break;
    case 1: // rewrite an attribute
      if (!attrs.empty())
        detail::write_attr(obj, attrs[in.ConsumeIntegralInRange<std::size_t>(0, attrs.size() - 1)],
                           in);
      break;
    case 2: // an attribute the readers look for
      detail::write_attr(obj, detail::known_name(in), in);
      break;
    case 3: // drop or replace a dataset
      if (o.dataset) {
        H5Oclose(obj);
        if (in.ConsumeBool())
          H5Ldelete(f, o.path.c_str(), H5P_DEFAULT);
        else
          detail::write_dataset(f, o.path, in);
        objects.clear(); // the list is stale now
        detail::visit(f, objects);
        continue;
      }
      break;
    default: // a dataset the readers look for, beside this object
      if (!o.dataset) {
        const std::string base = o.path == "/" ? "" : o.path;
        detail::write_dataset(f, base + "/" + detail::known_name(in), in);
      }
      break;
    }
    H5Oclose(obj);
  }
  H5Fclose(f);
  return true;
}

} // namespace cacc::fuzz
