#pragma once
/// \file
/// A thin RAII layer over the HDF5 C API that turns every failure into one clear cacc::Error.
/// (The C API rather than H5Cpp: it is stable across versions and reports errors as values.)
#include "cacc/core/error.hpp"

#include <hdf5.h>
#include <sys/mman.h>
#include <unistd.h>

#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <string>
#include <utility>
#include <vector>

namespace cacc::h5 {

/// An owned HDF5 identifier, closed with the matching H5?close.
class Handle {
public:
  using Closer = herr_t (*)(hid_t);
  Handle() = default;
  Handle(hid_t id, Closer close) : id_(id), close_(close) {}
  Handle(Handle&& o) noexcept : id_(std::exchange(o.id_, H5I_INVALID_HID)), close_(o.close_) {}
  Handle& operator=(Handle&& o) noexcept {
    reset();
    id_ = std::exchange(o.id_, H5I_INVALID_HID);
    close_ = o.close_;
    return *this;
  }
  Handle(const Handle&) = delete;
  Handle& operator=(const Handle&) = delete;
  ~Handle() { reset(); }
  hid_t get() const { return id_; }
  explicit operator bool() const { return id_ >= 0; }
  void reset() {
    if (id_ >= 0 && close_) close_(id_);
    id_ = H5I_INVALID_HID;
  }
  /// Closes now and says whether that worked (a dataset's buffered values are written when it
  /// is closed: a full disk shows here).
  herr_t close() {
    const herr_t r = id_ >= 0 && close_ ? close_(id_) : 0;
    id_ = H5I_INVALID_HID;
    return r;
  }
  /// Forgets the identifier without closing it.
  void release() noexcept { id_ = H5I_INVALID_HID; }

private:
  hid_t id_ = H5I_INVALID_HID;
  Closer close_ = nullptr;
};

namespace detail {
/// The machine's physical memory in bytes (a bound no array can exceed).
inline long double memory_bytes() {
  const long pages = ::sysconf(_SC_PHYS_PAGES), size = ::sysconf(_SC_PAGESIZE);
  return pages > 0 && size > 0 ? static_cast<long double>(pages) * size : 1e12L;
}
inline void quiet() {
  static const bool once = [] {
    // No clean-up at exit: a file whose close failed (a full disk) stays registered, and the
    // library's atexit handler then crashed closing it again (SIGSEGV in H5F__close_cb after the
    // error was printed). Every file is closed by its Handle; the process is ending anyway.
    H5dont_atexit();
    H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr); // we report errors ourselves, in one line
    return true;
  }();
  (void)once;
}
/// What HDF5 itself allocates around an open file and a dataset's read or write (its metadata
/// cache, a chunk cache, a chunk's filter buffers), with room to spare.
inline constexpr std::size_t hdf5_headroom = std::size_t(16) << 20;
/// libhdf5 does not check all of its own allocations: short of memory (ulimit -v) it wrote
/// through a null pointer (SIGSEGV in H5AC_create, opening a file, at a 30 MB cap). The memory
/// it works in is made sure of first (mapped and released, not malloc'ed: that would raise
/// malloc's mmap threshold) and, when it is not there, refused in one line naming the file.
inline void ensure_headroom(const std::string& what, std::size_t bytes = hdf5_headroom) {
  void* probe = ::mmap(nullptr, bytes, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
  if (probe == MAP_FAILED)
    throw Error(what + ": not enough memory for the HDF5 library (about " +
                std::to_string((bytes >> 20) + 1) + " MB more)");
  ::munmap(probe, bytes);
}
inline Handle check(hid_t id, Handle::Closer close, const std::string& what) {
  if (id < 0) throw Error(what);
  return Handle(id, close);
}
inline void check(herr_t r, const std::string& what) {
  if (r < 0) throw Error(what);
}
} // namespace detail

/// An HDF5 file opened for reading or created for writing; `where` names it in every error.
class File {
public:
  static File open(const std::string& path) {
    detail::quiet();
    std::error_code ec;
    if (!std::filesystem::is_regular_file(path, ec))
      throw Error(path + (std::filesystem::is_directory(path, ec) ? ": is a directory, not a file"
                          : std::filesystem::exists(path, ec)     ? ": is not a regular file"
                                                                  : ": no such file"));
    detail::ensure_headroom(path);
    hid_t id = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
    if (id < 0) throw Error(path + ": not a readable HDF5 file (corrupt or truncated?)");
    return File(Handle(id, H5Fclose), path);
  }
  static File create(const std::string& path) {
    detail::quiet();
    detail::ensure_headroom(path);
    hid_t id = H5Fcreate(path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
    if (id < 0) throw Error(path + ": cannot create file");
    File f(Handle(id, H5Fclose), path);
    f.writing_ = true;
    return f;
  }
  File(File&&) noexcept = default;
  File& operator=(File&&) noexcept = default;
  /// A file being written is not closed when an error unwinds past it: after a failed write
  /// (a full disk) HDF5 1.10's H5Fclose crashed (SIGSEGV in H5F__close); the identifier is left
  /// open instead, and the caller removes the half-written file (io::write_atomically does).
  ~File() {
    if (writing_ && std::uncaught_exceptions() > unwinding_) h_.release();
  }
  hid_t id() const { return h_.get(); }
  const std::string& path() const { return path_; }
  void close() {
    // Never closed twice: a failed close is not tried again by the destructor.
    if (h_ && h_.close() < 0) throw Error(path_ + ": cannot close file");
  }

private:
  File(Handle h, std::string p) : h_(std::move(h)), path_(std::move(p)) {}
  Handle h_;
  std::string path_;
  bool writing_ = false;
  int unwinding_ = std::uncaught_exceptions(); ///< exceptions in flight when it was made
};

namespace detail {
/// Refuses to follow an external link (to an object in another file): a log or model is read
/// from its own file only (a crafted log's link made cacc-convert copy any readable file).
inline herr_t refuse_external_link(const char*, const char*, const char*, const char*, unsigned*,
                                   hid_t, void*) {
  return -1;
}
} // namespace detail

/// Access property lists of the class `cls` (H5P_LINK_ACCESS for look-ups, H5P_DATASET_ACCESS
/// and H5P_GROUP_ACCESS for opens: both derive from link access) that refuse external links.
inline hid_t local_access(hid_t cls) {
  const hid_t p = H5Pcreate(cls);
  H5Pset_elink_cb(p, detail::refuse_external_link, nullptr);
  return p;
}
inline hid_t local_links() {
  static const hid_t p = local_access(H5P_LINK_ACCESS);
  return p;
}
inline hid_t local_dataset_access() {
  static const hid_t p = local_access(H5P_DATASET_ACCESS);
  return p;
}
inline hid_t local_group_access() {
  static const hid_t p = local_access(H5P_GROUP_ACCESS);
  return p;
}

/// Opens dataset `path` of `loc` for reading, refusing what would read another file: an
/// external link (local_links()), external storage (its values kept in files the dataset names)
/// and a virtual dataset (mapped from other files). Errors name `where` and the dataset.
inline Handle open_dataset(hid_t loc, const std::string& path, const std::string& where) {
  Handle ds = detail::check(H5Dopen2(loc, path.c_str(), local_dataset_access()), H5Dclose,
                            where + ": cannot open dataset " + path +
                                " (an external link to another file is refused)");
  Handle dcpl(H5Dget_create_plist(ds.get()), H5Pclose);
  if (dcpl.get() < 0 || H5Pget_external_count(dcpl.get()) != 0 ||
      H5Pget_layout(dcpl.get()) == H5D_VIRTUAL)
    throw Error(where + ": dataset " + path +
                " keeps its values in other files (external storage or a virtual dataset): "
                "refused");
  return ds;
}

/// True if every link along a '/'-separated path exists (H5Lexists needs each step checked).
inline bool exists(hid_t loc, const std::string& path) {
  std::string cur;
  std::size_t pos = 0;
  while (pos <= path.size()) {
    std::size_t next = path.find('/', pos);
    if (next == std::string::npos) next = path.size();
    if (next > pos) {
      cur += (cur.empty() && path[0] != '/' ? "" : "/") + path.substr(pos, next - pos);
      if (H5Lexists(loc, cur.c_str(), local_links()) <= 0) return false;
    }
    pos = next + 1;
  }
  return true;
}

inline Handle open_group(hid_t loc, const std::string& name, const std::string& where) {
  if (!exists(loc, name)) throw Error(where + ": missing group " + name);
  return detail::check(H5Gopen2(loc, name.c_str(), local_group_access()), H5Gclose,
                       where + ": cannot open group " + name +
                           " (an external link to another file is refused)");
}
inline Handle create_group(hid_t loc, const std::string& name, const std::string& where) {
  Handle lcpl(H5Pcreate(H5P_LINK_CREATE), H5Pclose);
  H5Pset_create_intermediate_group(lcpl.get(), 1);
  return detail::check(H5Gcreate2(loc, name.c_str(), lcpl.get(), H5P_DEFAULT, H5P_DEFAULT),
                       H5Gclose, where + ": cannot create group " + name);
}

inline bool has_attr(hid_t obj, const std::string& name) {
  return H5Aexists(obj, name.c_str()) > 0;
}

namespace detail {
inline Handle open_attr(hid_t obj, const std::string& name, const std::string& where) {
  if (!has_attr(obj, name)) throw Error(where + ": missing attribute '" + name + "'");
  return check(H5Aopen(obj, name.c_str(), H5P_DEFAULT), H5Aclose,
               where + ": cannot open attribute '" + name + "'");
}
inline hssize_t attr_points(hid_t attr) {
  Handle space(H5Aget_space(attr), H5Sclose);
  return H5Sget_simple_extent_npoints(space.get());
}
/// Refuses an attribute whose dataspace claims more values (`stored_each` bytes apiece in the
/// file) than the attribute stores: a crafted count is refused before anything is allocated for
/// it. Returns the count.
inline hssize_t checked_attr_points(hid_t attr, long double stored_each, const std::string& what) {
  const hssize_t n = attr_points(attr);
  if (static_cast<long double>(n) * stored_each >
      static_cast<long double>(H5Aget_storage_size(attr)))
    throw Error(what + " claims " + std::to_string(n) +
                " values, more than it stores (corrupt file?)");
  return n;
}
} // namespace detail

/// Strings, fixed- or variable-length (h5py writes str as variable-length UTF-8).
inline std::vector<std::string> read_string_attrs(hid_t obj, const std::string& name,
                                                  const std::string& where) {
  Handle a = detail::open_attr(obj, name, where);
  Handle type(H5Aget_type(a.get()), H5Tclose);
  if (H5Tget_class(type.get()) != H5T_STRING)
    throw Error(where + ": attribute '" + name + "' is not a string");
  // A variable-length string is stored as 16 bytes (its length and a global heap id).
  const bool variable = H5Tis_variable_str(type.get()) > 0;
  const hssize_t n = detail::checked_attr_points(
      a.get(), variable ? 16.0L : static_cast<long double>(H5Tget_size(type.get())),
      where + ": attribute '" + name + "'");
  std::vector<std::string> out;
  if (n <= 0) return out;
  if (variable) {
    Handle mem(H5Tcopy(H5T_C_S1), H5Tclose);
    H5Tset_size(mem.get(), H5T_VARIABLE);
    H5Tset_cset(mem.get(), H5Tget_cset(type.get()));
    std::vector<char*> ptrs(std::size_t(n), nullptr);
    detail::check(H5Aread(a.get(), mem.get(), ptrs.data()),
                  where + ": cannot read attribute '" + name + "'");
    for (char* p : ptrs) out.emplace_back(p ? p : "");
    Handle space(H5Aget_space(a.get()), H5Sclose);
    H5Dvlen_reclaim(mem.get(), space.get(), H5P_DEFAULT, ptrs.data());
  } else {
    const std::size_t len = H5Tget_size(type.get());
    std::vector<char> buf(len * std::size_t(n));
    detail::check(H5Aread(a.get(), type.get(), buf.data()),
                  where + ": cannot read attribute '" + name + "'");
    for (hssize_t i = 0; i < n; ++i) {
      const char* s = buf.data() + std::size_t(i) * len;
      std::size_t l = 0;
      while (l < len && s[l]) ++l;
      out.emplace_back(s, l);
    }
  }
  return out;
}
inline std::string read_string_attr(hid_t obj, const std::string& name, const std::string& where) {
  auto v = read_string_attrs(obj, name, where);
  if (v.size() != 1) throw Error(where + ": attribute '" + name + "' is not a single string");
  return v[0];
}

template <class T>
hid_t native_type();
template <>
inline hid_t native_type<double>() {
  return H5T_NATIVE_DOUBLE;
}
template <>
inline hid_t native_type<float>() {
  return H5T_NATIVE_FLOAT;
}
template <>
inline hid_t native_type<std::int64_t>() {
  return H5T_NATIVE_INT64;
}
template <>
inline hid_t native_type<std::uint8_t>() {
  return H5T_NATIVE_UINT8;
}

/// Numeric attribute values (converted by HDF5 from whatever numeric type is stored).
template <class T>
std::vector<T> read_numeric_attrs(hid_t obj, const std::string& name, const std::string& where) {
  Handle a = detail::open_attr(obj, name, where);
  Handle type(H5Aget_type(a.get()), H5Tclose);
  const auto cls = H5Tget_class(type.get());
  if (cls != H5T_INTEGER && cls != H5T_FLOAT)
    throw Error(where + ": attribute '" + name + "' is not numeric");
  const hssize_t n =
      detail::checked_attr_points(a.get(), static_cast<long double>(H5Tget_size(type.get())),
                                  where + ": attribute '" + name + "'");
  std::vector<T> v(std::size_t(std::max<hssize_t>(n, 0)));
  if (!v.empty())
    detail::check(H5Aread(a.get(), native_type<T>(), v.data()),
                  where + ": cannot read attribute '" + name + "'");
  return v;
}

inline void write_string_attrs(hid_t obj, const std::string& name,
                               const std::vector<std::string>& values, bool scalar,
                               const std::string& where) {
  Handle type(H5Tcopy(H5T_C_S1), H5Tclose);
  H5Tset_size(type.get(), H5T_VARIABLE);
  H5Tset_cset(type.get(), H5T_CSET_UTF8);
  const hsize_t n = values.size();
  Handle space = scalar ? Handle(H5Screate(H5S_SCALAR), H5Sclose)
                        : Handle(H5Screate_simple(1, &n, nullptr), H5Sclose);
  Handle a = detail::check(
      H5Acreate2(obj, name.c_str(), type.get(), space.get(), H5P_DEFAULT, H5P_DEFAULT), H5Aclose,
      where + ": cannot write attribute '" + name + "'");
  std::vector<const char*> ptrs;
  for (const auto& s : values) ptrs.push_back(s.c_str());
  detail::check(H5Awrite(a.get(), type.get(), ptrs.data()),
                where + ": cannot write attribute '" + name + "'");
}
inline void write_string_attr(hid_t obj, const std::string& name, const std::string& value,
                              const std::string& where) {
  write_string_attrs(obj, name, {value}, true, where);
}

template <class T>
void write_numeric_attrs(hid_t obj, const std::string& name, const std::vector<T>& values,
                         bool scalar, const std::string& where) {
  const hsize_t n = values.size();
  Handle space = scalar ? Handle(H5Screate(H5S_SCALAR), H5Sclose)
                        : Handle(H5Screate_simple(1, &n, nullptr), H5Sclose);
  Handle a = detail::check(
      H5Acreate2(obj, name.c_str(), native_type<T>(), space.get(), H5P_DEFAULT, H5P_DEFAULT),
      H5Aclose, where + ": cannot write attribute '" + name + "'");
  detail::check(H5Awrite(a.get(), native_type<T>(), values.data()),
                where + ": cannot write attribute '" + name + "'");
}

/// A numeric dataset read whole, converted to T; dims as stored.
template <class T>
struct Array {
  std::vector<std::size_t> dims; ///< of what was read (rows: the range's)
  std::vector<T> data;
  std::size_t total_rows = 0; ///< the dataset's first dimension, whatever range was read
};

/// Rows [begin, end) of a dataset's first dimension; the default: all of them.
struct Rows {
  std::size_t begin = 0, end = std::size_t(-1);
  bool all() const noexcept { return begin == 0 && end == std::size_t(-1); }
};

inline std::string dims_str(const std::vector<std::size_t>& d) {
  std::string s = "[";
  for (std::size_t i = 0; i < d.size(); ++i) s += (i ? ", " : "") + std::to_string(d[i]);
  return s + "]";
}

/// Refuses, before anything is allocated, a dataset whose header claims more values than fit in
/// memory (`in_memory` bytes each) or than its file can hold (`in_file` bytes each): a crafted
/// header can claim any size, as the data is read lazily, and std::bad_alloc or a 10 GB
/// allocation followed. Deflate, the strongest filter cacc writes, compresses at most about
/// 1032:1, so no dataset holds more than 1100 bytes per byte of its file.
inline void check_claim(hid_t obj, long double values, std::size_t in_memory, std::size_t in_file,
                        const std::string& what) {
  if (values * static_cast<long double>(in_memory) > detail::memory_bytes())
    throw Error(what + " (" + std::to_string(static_cast<double>(values * in_memory / 1e9)) +
                " GB), more than this machine's memory");
  if (const hid_t file = H5Iget_file_id(obj); file >= 0) {
    hsize_t file_bytes = 0;
    const bool sized = H5Fget_filesize(file, &file_bytes) >= 0;
    H5Fclose(file);
    const long double most = 1100.0L * static_cast<long double>(file_bytes) + (1 << 20);
    if (sized && values * static_cast<long double>(in_file) > most)
      throw Error(what + ", more than a file of " + std::to_string(file_bytes) +
                  " bytes can hold (corrupt file?)");
  }
}

template <class T>
Array<T> read_array(hid_t loc, const std::string& path, const std::string& where, Rows rows = {}) {
  if (!exists(loc, path)) throw Error(where + ": missing dataset " + path);
  Handle ds = open_dataset(loc, path, where);
  Handle type(H5Dget_type(ds.get()), H5Tclose);
  const auto cls = H5Tget_class(type.get());
  if (cls != H5T_INTEGER && cls != H5T_FLOAT)
    throw Error(where + ": dataset " + path + " is not numeric");
  Handle space(H5Dget_space(ds.get()), H5Sclose);
  const int rank = H5Sget_simple_extent_ndims(space.get());
  if (rank < 0) throw Error(where + ": dataset " + path + " has no readable shape");
  std::vector<hsize_t> d(static_cast<std::size_t>(rank));
  H5Sget_simple_extent_dims(space.get(), d.data(), nullptr);
  Array<T> a;
  std::size_t n = 1;
  long double claimed = 1;
  for (auto x : d) a.dims.push_back(std::size_t(x)), n *= std::size_t(x), claimed *= x;
  check_claim(ds.get(), claimed, sizeof(T), H5Tget_size(type.get()),
              where + ": dataset " + path + " claims " + dims_str(a.dims) + " values");
  a.total_rows = d.empty() ? 0 : std::size_t(d[0]);
  if (!rows.all() && !d.empty()) { // a hyperslab of rows: only they are read into memory
    const std::size_t b = std::min(rows.begin, a.total_rows),
                      e = std::max(b, std::min(rows.end, a.total_rows));
    a.dims[0] = e - b;
    n = 1;
    for (auto x : a.dims) n *= x;
    a.data.resize(n);
    if (n == 0) return a;
    std::vector<hsize_t> start(d.size(), 0), count = d;
    start[0] = b, count[0] = e - b;
    detail::check(H5Sselect_hyperslab(space.get(), H5S_SELECT_SET, start.data(), nullptr,
                                      count.data(), nullptr),
                  where + ": cannot select rows of dataset " + path);
    Handle mem(H5Screate_simple(int(count.size()), count.data(), nullptr), H5Sclose);
    detail::ensure_headroom(where);
    detail::check(
        H5Dread(ds.get(), native_type<T>(), mem.get(), space.get(), H5P_DEFAULT, a.data.data()),
        where + ": cannot read dataset " + path + " (corrupt or truncated file?)");
    return a;
  }
  a.data.resize(n);
  if (n > 0) {
    detail::ensure_headroom(where);
    detail::check(H5Dread(ds.get(), native_type<T>(), H5S_ALL, H5S_ALL, H5P_DEFAULT, a.data.data()),
                  where + ": cannot read dataset " + path + " (corrupt or truncated file?)");
  }
  return a;
}

/// Writes a dataset; `chunk_rows` > 0 stores it in chunks of that many rows (first dimension),
/// deflate-compressed (level 4) when the library has the filter.
template <class T>
void write_array(hid_t loc, const std::string& path, const std::vector<std::size_t>& dims,
                 const T* data, const std::string& where, std::size_t chunk_rows = 0) {
  std::vector<hsize_t> d(dims.begin(), dims.end());
  Handle space(H5Screate_simple(int(d.size()), d.data(), nullptr), H5Sclose);
  Handle lcpl(H5Pcreate(H5P_LINK_CREATE), H5Pclose);
  H5Pset_create_intermediate_group(lcpl.get(), 1);
  Handle dcpl(H5Pcreate(H5P_DATASET_CREATE), H5Pclose);
  if (chunk_rows > 0 && !d.empty() && d[0] > 0) {
    std::vector<hsize_t> c = d;
    c[0] = std::min<hsize_t>(d[0], chunk_rows);
    H5Pset_chunk(dcpl.get(), int(c.size()), c.data());
    if (H5Zfilter_avail(H5Z_FILTER_DEFLATE) > 0) H5Pset_deflate(dcpl.get(), 4);
  }
  Handle ds = detail::check(H5Dcreate2(loc, path.c_str(), native_type<T>(), space.get(), lcpl.get(),
                                       dcpl.get(), H5P_DEFAULT),
                            H5Dclose, where + ": cannot create dataset " + path);
  detail::ensure_headroom(where);
  detail::check(H5Dwrite(ds.get(), native_type<T>(), H5S_ALL, H5S_ALL, H5P_DEFAULT, data),
                where + ": cannot write dataset " + path);
  detail::check(ds.close(), where + ": cannot write dataset " + path); // (buffered values)
}

} // namespace cacc::h5
