#include "h5.hpp"

#include <algorithm>
#include <cstring>
#include <functional>
#include <optional>

namespace grancorr::formats::h5 {

void silence_errors() {
  // Debian's HDF5 is built thread-safe, and there the automatic error printing is set per thread:
  // each thread that calls HDF5 (e.g. corr's frame readers) must switch it off for itself.
  thread_local bool silenced = false;
  if (!silenced) {
    H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
    silenced = true;
  }
}

const char* const corrupted = "checksum mismatch: the stored data are corrupted";

namespace {
herr_t walk_cb(unsigned n, const H5E_error2_t* err, void* client) {
  auto* out = static_cast<std::string*>(client);
  // The deepest frame (highest n) is usually the most specific; keep the first non-empty one too.
  if (err && err->desc && *err->desc) {
    std::string msg = err->desc;
    char minor[128] = {0};
    if (H5Eget_msg(err->min_num, nullptr, minor, sizeof minor) > 0 && msg.find(minor) == std::string::npos) {
      msg += " (" + std::string(minor) + ")";
    }
    if (n == 0 || out->empty()) *out = msg;
  }
  return 0;
}
}  // namespace

std::string last_error() {
  std::string out;
  H5Ewalk2(H5E_DEFAULT, H5E_WALK_UPWARD, walk_cb, &out);
  H5Eclear2(H5E_DEFAULT);
  // HDF5 words a checksum mismatch differently for raw data (Fletcher32 filter) and metadata; say
  // what it means for the user once, in the same words everywhere.
  if (out.find("checksum") != std::string::npos) return corrupted;
  return out;
}

void Handle::reset() noexcept {
  if (id_ < 0) return;
  switch (H5Iget_type(id_)) {
    case H5I_FILE:
      H5Fclose(id_);
      break;
    case H5I_GROUP:
      H5Gclose(id_);
      break;
    case H5I_DATASET:
      H5Dclose(id_);
      break;
    case H5I_DATASPACE:
      H5Sclose(id_);
      break;
    case H5I_DATATYPE:
      H5Tclose(id_);
      break;
    case H5I_ATTR:
      H5Aclose(id_);
      break;
    case H5I_GENPROP_LST:
      H5Pclose(id_);
      break;
    default:
      break;
  }
  id_ = H5I_INVALID_HID;
}

void Ctx::fail(const std::string& object, const std::string& problem) const {
  throw FormatError(file, object, problem);
}

hid_t Ctx::check(hid_t id, const std::string& object, const std::string& what) const {
  if (id < 0) {
    const std::string e = last_error();
    fail(object, what + (e.empty() ? "" : ": " + e));
  }
  return id;
}

void Ctx::check(herr_t status, const std::string& object, const std::string& what) const {
  if (status < 0) {
    const std::string e = last_error();
    fail(object, what + (e.empty() ? "" : ": " + e));
  }
}

bool exists(hid_t loc, const std::string& path) {
  // H5Lexists needs every intermediate component to exist; check them one by one.
  std::size_t pos = (!path.empty() && path[0] == '/') ? 1 : 0;
  while (true) {
    const auto slash = path.find('/', pos);
    const std::string prefix = path.substr(0, slash);
    if (!prefix.empty() && prefix != "/") {
      if (H5Lexists(loc, prefix.c_str(), H5P_DEFAULT) <= 0) return false;
    }
    if (slash == std::string::npos) return true;
    pos = slash + 1;
  }
}

std::vector<std::string> link_names(const Ctx& c, hid_t loc, const std::string& path) {
  std::vector<std::string> names;
  c.check(H5Literate(
              loc, H5_INDEX_NAME, H5_ITER_INC, nullptr,
              [](hid_t, const char* name, const H5L_info_t*, void* data) -> herr_t {
                static_cast<std::vector<std::string>*>(data)->emplace_back(name);
                return 0;
              },
              &names),
          path, "cannot list the members");
  return names;
}

Handle open_group(const Ctx& c, hid_t loc, const std::string& path) {
  if (!exists(loc, path)) c.fail(path, "missing group");
  H5O_info_t info;
  if (H5Oget_info_by_name2(loc, path.c_str(), &info, H5O_INFO_BASIC, H5P_DEFAULT) < 0 || info.type != H5O_TYPE_GROUP) {
    H5Eclear2(H5E_DEFAULT);
    c.fail(path, "is not a group");
  }
  return Handle(c.check(H5Gopen2(loc, path.c_str(), H5P_DEFAULT), path, "cannot open group"));
}

Handle open_dataset(const Ctx& c, hid_t loc, const std::string& path) {
  if (!exists(loc, path)) c.fail(path, "missing dataset");
  H5O_info_t info;
  if (H5Oget_info_by_name2(loc, path.c_str(), &info, H5O_INFO_BASIC, H5P_DEFAULT) < 0 ||
      info.type != H5O_TYPE_DATASET) {
    H5Eclear2(H5E_DEFAULT);
    c.fail(path, "is not a dataset");
  }
  return Handle(c.check(H5Dopen2(loc, path.c_str(), H5P_DEFAULT), path, "cannot open dataset"));
}

Handle create_group(const Ctx& c, hid_t loc, const std::string& path) {
  Handle lcpl(H5Pcreate(H5P_LINK_CREATE));
  H5Pset_create_intermediate_group(lcpl, 1);
  return Handle(c.check(H5Gcreate2(loc, path.c_str(), lcpl, H5P_DEFAULT, H5P_DEFAULT), path, "cannot create group"));
}

std::vector<std::uint64_t> shape(const Ctx& c, hid_t dset, const std::string& path) {
  Handle space(c.check(H5Dget_space(dset), path, "cannot get dataspace"));
  const int rank = H5Sget_simple_extent_ndims(space);
  if (rank < 0) c.fail(path, "cannot read the rank");
  std::vector<hsize_t> dims(static_cast<std::size_t>(rank));
  if (rank > 0) H5Sget_simple_extent_dims(space, dims.data(), nullptr);
  return {dims.begin(), dims.end()};
}

std::string type_name(hid_t dset) {
  Handle t(H5Dget_type(dset));
  if (!t.valid()) return "unknown";
  const auto cls = H5Tget_class(t);
  const std::size_t size = H5Tget_size(t);
  if (cls == H5T_FLOAT) return size == 4 ? "float32" : size == 8 ? "float64" : "float" + std::to_string(8 * size);
  if (cls == H5T_INTEGER)
    return std::string(H5Tget_sign(t) == H5T_SGN_NONE ? "uint" : "int") + std::to_string(8 * size);
  if (cls == H5T_STRING) return "string";
  return "other";
}

namespace {
// Fixed-length, NUL-terminated strings of one common length (the longest + 1), and their type.
struct FixedStrings {
  Handle type;
  std::vector<char> bytes;
};
FixedStrings fixed_strings(const std::vector<std::string>& v, H5T_cset_t cset) {
  std::size_t len = 1;
  for (const auto& s : v) len = std::max(len, s.size() + 1);
  FixedStrings out{Handle(H5Tcopy(H5T_C_S1)), std::vector<char>(len * v.size(), '\0')};
  for (std::size_t i = 0; i < v.size(); ++i) v[i].copy(out.bytes.data() + i * len, v[i].size());
  H5Tset_size(out.type, len);
  H5Tset_strpad(out.type, H5T_STR_NULLTERM);
  H5Tset_cset(out.type, cset);
  return out;
}

Handle scalar_space() { return Handle(H5Screate(H5S_SCALAR)); }
Handle simple_space(const std::vector<std::uint64_t>& dims) {
  std::vector<hsize_t> d(dims.begin(), dims.end());
  return Handle(H5Screate_simple(static_cast<int>(d.size()), d.data(), nullptr));
}
}  // namespace

void write_attr(const Ctx& c, hid_t obj, const std::string& name, const ParameterValue& v) {
  Handle space = scalar_space();
  if (H5Aexists(obj, name.c_str()) > 0) H5Adelete(obj, name.c_str());
  if (const auto* i = std::get_if<std::int64_t>(&v)) {
    Handle a(c.check(H5Acreate2(obj, name.c_str(), H5T_STD_I64LE, space, H5P_DEFAULT, H5P_DEFAULT), name,
                     "cannot create attribute"));
    c.check(H5Awrite(a, H5T_NATIVE_INT64, i), name, "cannot write attribute");
  } else if (const auto* d = std::get_if<double>(&v)) {
    Handle a(c.check(H5Acreate2(obj, name.c_str(), H5T_IEEE_F64LE, space, H5P_DEFAULT, H5P_DEFAULT), name,
                     "cannot create attribute"));
    c.check(H5Awrite(a, H5T_NATIVE_DOUBLE, d), name, "cannot write attribute");
  } else {
    // Fixed-length strings: HDF5 1.10.8 crashes when H5Ocopy copies a group whose dense attribute
    // storage (more than 8 attributes) holds variable-length strings, as a results update does.
    const auto& s = std::get<std::string>(v);
    Handle t(H5Tcopy(H5T_C_S1));
    H5Tset_size(t, s.size() + 1);
    H5Tset_strpad(t, H5T_STR_NULLTERM);
    H5Tset_cset(t, H5T_CSET_UTF8);
    Handle a(
        c.check(H5Acreate2(obj, name.c_str(), t, space, H5P_DEFAULT, H5P_DEFAULT), name, "cannot create attribute"));
    c.check(H5Awrite(a, t, s.c_str()), name, "cannot write attribute");
  }
}

void write_attr_ints(const Ctx& c, hid_t obj, const std::string& name, const std::vector<int>& v) {
  Handle space = simple_space({v.size()});
  Handle a(c.check(H5Acreate2(obj, name.c_str(), H5T_STD_I32LE, space, H5P_DEFAULT, H5P_DEFAULT), name,
                   "cannot create attribute"));
  c.check(H5Awrite(a, H5T_NATIVE_INT, v.data()), name, "cannot write attribute");
}

void write_attr_strings(const Ctx& c, hid_t obj, const std::string& name, const std::vector<std::string>& v) {
  // Fixed-length strings: the H5MD convention for small string arrays such as box/boundary.
  const FixedStrings f = fixed_strings(v, H5T_CSET_ASCII);
  Handle space = simple_space({v.size()});
  Handle a(
      c.check(H5Acreate2(obj, name.c_str(), f.type, space, H5P_DEFAULT, H5P_DEFAULT), name, "cannot create attribute"));
  c.check(H5Awrite(a, f.type, f.bytes.data()), name, "cannot write attribute");
}

bool has_attr(hid_t obj, const std::string& name) { return H5Aexists(obj, name.c_str()) > 0; }

namespace {
Handle open_attr(const Ctx& c, hid_t obj, const std::string& obj_path, const std::string& name) {
  if (!has_attr(obj, name)) c.fail(obj_path, "missing attribute '" + name + "'");
  return Handle(c.check(H5Aopen(obj, name.c_str(), H5P_DEFAULT), obj_path, "cannot open attribute '" + name + "'"));
}

std::vector<std::string> read_string_values(const Ctx& c, hid_t type, hid_t space, const std::string& where,
                                            const std::function<herr_t(hid_t, void*)>& read) {
  const hssize_t n = H5Sget_simple_extent_npoints(space);
  std::vector<std::string> out;
  if (n <= 0) return out;
  if (H5Tis_variable_str(type) > 0) {
    std::vector<char*> ptrs(static_cast<std::size_t>(n), nullptr);
    Handle mt(H5Tcopy(H5T_C_S1));
    H5Tset_size(mt, H5T_VARIABLE);
    H5Tset_cset(mt, H5Tget_cset(type));
    c.check(read(mt, ptrs.data()), where, "cannot read strings");
    for (char* p : ptrs) out.emplace_back(p ? p : "");
    H5Dvlen_reclaim(mt, space, H5P_DEFAULT, ptrs.data());
  } else {
    const std::size_t len = H5Tget_size(type);
    std::vector<char> buf(len * static_cast<std::size_t>(n) + 1, '\0');
    Handle mt(H5Tcopy(type));
    c.check(read(mt, buf.data()), where, "cannot read strings");
    for (hssize_t i = 0; i < n; ++i) {
      const char* p = buf.data() + static_cast<std::size_t>(i) * len;
      out.emplace_back(p, strnlen(p, len));
    }
  }
  return out;
}
}  // namespace

ParameterValue read_attr(const Ctx& c, hid_t obj, const std::string& obj_path, const std::string& name) {
  Handle a = open_attr(c, obj, obj_path, name);
  Handle t(H5Aget_type(a));
  Handle space(H5Aget_space(a));
  const std::string where = obj_path + "@" + name;
  const auto cls = H5Tget_class(t);
  if (cls == H5T_STRING) {
    auto v = read_string_values(c, t, space, where, [&](hid_t mt, void* buf) { return H5Aread(a, mt, buf); });
    return v.empty() ? std::string() : v.front();
  }
  if (H5Sget_simple_extent_npoints(space) != 1) c.fail(where, "expected a scalar attribute");
  if (cls == H5T_INTEGER) {
    std::int64_t v = 0;
    c.check(H5Aread(a, H5T_NATIVE_INT64, &v), where, "cannot read");
    return v;
  }
  if (cls == H5T_FLOAT) {
    double v = 0;
    c.check(H5Aread(a, H5T_NATIVE_DOUBLE, &v), where, "cannot read");
    return v;
  }
  c.fail(where, "unsupported attribute type");
}

std::vector<std::int64_t> read_attr_ints(const Ctx& c, hid_t obj, const std::string& obj_path,
                                         const std::string& name) {
  Handle a = open_attr(c, obj, obj_path, name);
  Handle t(H5Aget_type(a));
  if (H5Tget_class(t) != H5T_INTEGER) c.fail(obj_path + "@" + name, "expected integers");
  Handle space(H5Aget_space(a));
  std::vector<std::int64_t> v(static_cast<std::size_t>(std::max<hssize_t>(0, H5Sget_simple_extent_npoints(space))));
  if (!v.empty()) c.check(H5Aread(a, H5T_NATIVE_INT64, v.data()), obj_path + "@" + name, "cannot read");
  return v;
}

std::vector<std::string> read_attr_strings(const Ctx& c, hid_t obj, const std::string& obj_path,
                                           const std::string& name) {
  Handle a = open_attr(c, obj, obj_path, name);
  Handle t(H5Aget_type(a));
  if (H5Tget_class(t) != H5T_STRING) c.fail(obj_path + "@" + name, "expected strings");
  Handle space(H5Aget_space(a));
  return read_string_values(c, t, space, obj_path + "@" + name,
                            [&](hid_t mt, void* buf) { return H5Aread(a, mt, buf); });
}

std::vector<std::string> attr_names(hid_t obj) {
  std::vector<std::string> names;
  H5Aiterate2(
      obj, H5_INDEX_NAME, H5_ITER_INC, nullptr,
      [](hid_t, const char* name, const H5A_info_t*, void* data) -> herr_t {
        static_cast<std::vector<std::string>*>(data)->emplace_back(name);
        return 0;
      },
      &names);
  return names;
}

namespace {
void set_checksummed_chunks(const Ctx& c, hid_t dcpl, const std::string& path,
                            const std::vector<std::uint64_t>& chunk) {
  const std::vector<hsize_t> dims(chunk.begin(), chunk.end());
  c.check(H5Pset_chunk(dcpl, static_cast<int>(dims.size()), dims.data()), path, "cannot set chunking");
  // Last in the pipeline, so that it checks the bytes as stored (after shuffle and deflate): a
  // flipped bit is reported as corruption before decompression can fail on it.
  c.check(H5Pset_fletcher32(dcpl), path, "cannot set the Fletcher32 checksum");
}
}  // namespace

void write_dataset(const Ctx& c, hid_t loc, const std::string& path, hid_t file_type, hid_t mem_type, const void* data,
                   const std::vector<std::uint64_t>& shape_) {
  Handle space = simple_space(shape_);
  c.check(space.get(), path, "cannot create dataspace");
  Handle lcpl(H5Pcreate(H5P_LINK_CREATE));
  H5Pset_create_intermediate_group(lcpl, 1);
  std::uint64_t n = 1;
  for (auto s : shape_) n *= s;
  // Checksummed numeric data need chunked storage; an empty dataset has no chunk, and a filter on
  // variable-length strings would cover only their heap references, so those stay contiguous.
  Handle dcpl(H5Pcreate(H5P_DATASET_CREATE));
  if (n > 0 && !shape_.empty() && H5Tdetect_class(file_type, H5T_VLEN) <= 0 && H5Tis_variable_str(file_type) <= 0) {
    std::vector<std::uint64_t> chunk(shape_);
    // About 1 MiB per chunk (HDF5's default chunk cache), whole rows along the first dimension.
    const std::uint64_t row_bytes = H5Tget_size(file_type) * (n / shape_[0]);
    chunk[0] =
        std::clamp<std::uint64_t>((std::uint64_t{1} << 20) / std::max<std::uint64_t>(1, row_bytes), 1, shape_[0]);
    set_checksummed_chunks(c, dcpl, path, chunk);
  }
  Handle d(
      c.check(H5Dcreate2(loc, path.c_str(), file_type, space, lcpl, dcpl, H5P_DEFAULT), path, "cannot create dataset"));
  if (n > 0) c.check(H5Dwrite(d, mem_type, H5S_ALL, H5S_ALL, H5P_DEFAULT, data), path, "cannot write dataset");
}

void write_strings(const Ctx& c, hid_t loc, const std::string& path, const std::vector<std::string>& v) {
  // Fixed-length strings, so that they are chunked and checksummed like numeric data: a
  // variable-length string lives in the global heap, whose references HDF5 1.10 follows unchecked
  // (a flipped byte in one crashed H5HG_read). Readers still accept variable-length strings.
  const FixedStrings f = fixed_strings(v, H5T_CSET_UTF8);
  write_dataset(c, loc, path, f.type, f.type, f.bytes.data(), {v.size()});
}

std::vector<std::string> read_strings(const Ctx& c, hid_t loc, const std::string& path) {
  Handle d = open_dataset(c, loc, path);
  Handle t(H5Dget_type(d));
  if (H5Tget_class(t) != H5T_STRING) c.fail(path, "expected a string dataset");
  Handle space(H5Dget_space(d));
  return read_string_values(c, t, space, path,
                            [&](hid_t mt, void* buf) { return H5Dread(d, mt, H5S_ALL, H5S_ALL, H5P_DEFAULT, buf); });
}

Handle create_extendible(const Ctx& c, hid_t loc, const std::string& path, hid_t file_type,
                         const std::vector<std::uint64_t>& row_shape, std::uint64_t chunk_rows, int gzip,
                         const void* fill) {
  std::vector<hsize_t> dims{0}, maxdims{H5S_UNLIMITED}, chunk{std::max<std::uint64_t>(1, chunk_rows)};
  for (auto s : row_shape) {
    dims.push_back(s);
    maxdims.push_back(s);
    chunk.push_back(std::max<std::uint64_t>(1, s));
  }
  Handle space(H5Screate_simple(static_cast<int>(dims.size()), dims.data(), maxdims.data()));
  Handle dcpl(H5Pcreate(H5P_DATASET_CREATE));
  if (gzip > 0) {
    c.check(H5Pset_shuffle(dcpl), path, "cannot set the shuffle filter");
    c.check(H5Pset_deflate(dcpl, static_cast<unsigned>(gzip)), path, "cannot set compression");
  }
  set_checksummed_chunks(c, dcpl, path, {chunk.begin(), chunk.end()});
  if (fill) c.check(H5Pset_fill_value(dcpl, file_type, fill), path, "cannot set the fill value");
  Handle lcpl(H5Pcreate(H5P_LINK_CREATE));
  H5Pset_create_intermediate_group(lcpl, 1);
  return Handle(
      c.check(H5Dcreate2(loc, path.c_str(), file_type, space, lcpl, dcpl, H5P_DEFAULT), path, "cannot create dataset"));
}

namespace {
std::vector<hsize_t> dims_of(hid_t dset) {
  Handle space(H5Dget_space(dset));
  const int rank = H5Sget_simple_extent_ndims(space);
  std::vector<hsize_t> d(static_cast<std::size_t>(std::max(rank, 0)));
  if (rank > 0) H5Sget_simple_extent_dims(space, d.data(), nullptr);
  return d;
}
}  // namespace

void append_rows(const Ctx& c, hid_t dset, const std::string& path, hid_t mem_type, const void* data,
                 std::uint64_t rows, std::uint64_t first_row) {
  if (rows == 0) return;
  auto dims = dims_of(dset);
  dims[0] = first_row + rows;
  c.check(H5Dset_extent(dset, dims.data()), path, "cannot extend dataset");
  Handle fspace(H5Dget_space(dset));
  std::vector<hsize_t> start(dims.size(), 0), count(dims);
  start[0] = first_row;
  count[0] = rows;
  c.check(H5Sselect_hyperslab(fspace, H5S_SELECT_SET, start.data(), nullptr, count.data(), nullptr), path,
          "cannot select rows");
  Handle mspace(H5Screate_simple(static_cast<int>(count.size()), count.data(), nullptr));
  c.check(H5Dwrite(dset, mem_type, mspace, fspace, H5P_DEFAULT, data), path, "cannot write rows");
}

void set_rows(const Ctx& c, hid_t dset, const std::string& path, std::uint64_t rows) {
  auto dims = dims_of(dset);
  dims[0] = rows;
  c.check(H5Dset_extent(dset, dims.data()), path, "cannot resize dataset");
}

namespace {
// Reads rows [first, first + rows); nothing on success, else HDF5's message (taken before the handles
// close: every later API call clears the error stack).
std::optional<std::string> read_hyperslab(hid_t dset, const std::vector<hsize_t>& dims, hid_t mem_type, void* out,
                                          std::uint64_t first, std::uint64_t rows) {
  Handle fspace(H5Dget_space(dset));
  std::vector<hsize_t> start(dims.size(), 0), count(dims);
  start[0] = first;
  count[0] = rows;
  if (H5Sselect_hyperslab(fspace, H5S_SELECT_SET, start.data(), nullptr, count.data(), nullptr) < 0)
    return last_error();
  Handle mspace(H5Screate_simple(static_cast<int>(count.size()), count.data(), nullptr));
  if (H5Dread(dset, mem_type, mspace, fspace, H5P_DEFAULT, out) < 0) return last_error();
  return std::nullopt;
}

// After a checksum failure: the rows [a, b) of the first chunk in [first, first + count) that
// fails to read, found by reading the chunks one at a time.
std::pair<std::uint64_t, std::uint64_t> corrupted_rows(hid_t dset, const std::vector<hsize_t>& dims, hid_t mem_type,
                                                       std::uint64_t first, std::uint64_t count) {
  Handle dcpl(H5Dget_create_plist(dset));
  std::vector<hsize_t> chunk(dims.size(), 0);
  if (H5Pget_layout(dcpl) != H5D_CHUNKED || H5Pget_chunk(dcpl, static_cast<int>(chunk.size()), chunk.data()) < 0 ||
      chunk[0] == 0) {
    return {first, first + count};
  }
  std::uint64_t per_row = H5Tget_size(mem_type);
  for (std::size_t i = 1; i < dims.size(); ++i) per_row *= dims[i];
  std::vector<unsigned char> scratch;
  const std::uint64_t rows = chunk[0];
  for (std::uint64_t a = first - first % rows; a < first + count; a += rows) {
    const std::uint64_t lo = std::max(a, first), hi = std::min(a + rows, first + count);
    scratch.resize((hi - lo) * per_row);
    if (read_hyperslab(dset, dims, mem_type, scratch.data(), lo, hi - lo)) return {lo, hi};
  }
  return {first, first + count};
}
}  // namespace

void read_rows(const Ctx& c, hid_t dset, const std::string& path, hid_t mem_type, void* out, std::uint64_t first,
               std::uint64_t count_rows, std::int64_t frame) {
  silence_errors();  // reads may come from worker threads
  if (count_rows == 0) return;
  auto dims = dims_of(dset);
  if (dims.empty() || first + count_rows > dims[0]) c.fail(path, "rows out of range");
  const auto failed = read_hyperslab(dset, dims, mem_type, out, first, count_rows);
  if (!failed) return;
  const std::string& e = *failed;
  if (e != corrupted) c.fail(path, "cannot read (file truncated or corrupted?)" + (e.empty() ? "" : ": " + e));
  // Name the frame whose stored bytes no longer match their checksum.
  const auto [a, b] = corrupted_rows(dset, dims, mem_type, first, count_rows);
  const std::string rows = b - a == 1 ? std::to_string(a) : std::to_string(a) + " to " + std::to_string(b - 1);
  if (frame >= 0) c.fail(path, std::string(corrupted) + " (frame " + std::to_string(frame) + ", rows " + rows + ")");
  c.fail(path, std::string(corrupted) + (b - a == 1 ? " (frame " : " (frames ") + rows + ")");
}

}  // namespace grancorr::formats::h5
