#pragma once
// Thin RAII and error layer over the HDF5 C API, private to formats/. Every failing call becomes a
// FormatError naming the file, the object and HDF5's own description of the problem.
#include <hdf5.h>

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "grancorr/formats/error.hpp"
#include "grancorr/formats/trajectory.hpp"

namespace grancorr::formats::h5 {

// Turns off HDF5's automatic error printing for the calling thread (we report errors ourselves);
// cheap after the first call in a thread.
void silence_errors();
extern const char* const corrupted;
// The innermost message of HDF5's current error stack, or "" when empty; a checksum mismatch of
// data or metadata is always reported as `corrupted`.
std::string last_error();

// An owned hid_t, closed with the right H5*close for its type.
class Handle {
 public:
  Handle() = default;
  explicit Handle(hid_t id) : id_(id) {}
  ~Handle() { reset(); }
  Handle(const Handle&) = delete;
  Handle& operator=(const Handle&) = delete;
  Handle(Handle&& o) noexcept : id_(std::exchange(o.id_, H5I_INVALID_HID)) {}
  Handle& operator=(Handle&& o) noexcept {
    if (this != &o) {
      reset();
      id_ = std::exchange(o.id_, H5I_INVALID_HID);
    }
    return *this;
  }
  [[nodiscard]] hid_t get() const noexcept { return id_; }
  [[nodiscard]] bool valid() const noexcept { return id_ >= 0; }
  operator hid_t() const noexcept { return id_; }  // NOLINT: used where the C API wants an id
  void reset() noexcept;
  [[nodiscard]] hid_t release() noexcept { return std::exchange(id_, H5I_INVALID_HID); }  // the caller closes it

 private:
  hid_t id_ = H5I_INVALID_HID;
};

// Context for error messages: which file we are working on.
struct Ctx {
  std::string file;
  [[noreturn]] void fail(const std::string& object, const std::string& problem) const;
  // Throws when id < 0, with HDF5's message appended.
  hid_t check(hid_t id, const std::string& object, const std::string& what) const;
  void check(herr_t status, const std::string& object, const std::string& what) const;
};

bool exists(hid_t loc, const std::string& path);  // every component of path is a link
// The names of the links in the group `loc` (by name); `path` names it in an error.
std::vector<std::string> link_names(const Ctx& c, hid_t loc, const std::string& path);
Handle open_group(const Ctx& c, hid_t loc, const std::string& path);
Handle open_dataset(const Ctx& c, hid_t loc, const std::string& path);
Handle create_group(const Ctx& c, hid_t loc, const std::string& path);  // intermediate groups too
std::vector<std::uint64_t> shape(const Ctx& c, hid_t dset, const std::string& path);
std::string type_name(hid_t dset);  // "float32", "float64", "int32", "int64", "string", ...

// Attributes (scalar or 1-D).
void write_attr(const Ctx& c, hid_t obj, const std::string& name, const ParameterValue& v);
void write_attr_ints(const Ctx& c, hid_t obj, const std::string& name, const std::vector<int>& v);
void write_attr_strings(const Ctx& c, hid_t obj, const std::string& name, const std::vector<std::string>& v);
bool has_attr(hid_t obj, const std::string& name);
ParameterValue read_attr(const Ctx& c, hid_t obj, const std::string& obj_path, const std::string& name);
std::vector<std::int64_t> read_attr_ints(const Ctx& c, hid_t obj, const std::string& obj_path, const std::string& name);
std::vector<std::string> read_attr_strings(const Ctx& c, hid_t obj, const std::string& obj_path,
                                           const std::string& name);
std::vector<std::string> attr_names(hid_t obj);

// Fixed-size datasets written at once.
void write_dataset(const Ctx& c, hid_t loc, const std::string& path, hid_t file_type, hid_t mem_type, const void* data,
                   const std::vector<std::uint64_t>& shape);
void write_strings(const Ctx& c, hid_t loc, const std::string& path, const std::vector<std::string>& v);
std::vector<std::string> read_strings(const Ctx& c, hid_t loc, const std::string& path);

// An extendible dataset along its first dimension, with the given chunk shape. Every chunked
// dataset (these, and the non-empty numeric ones of write_dataset) carries a Fletcher32 checksum.
Handle create_extendible(const Ctx& c, hid_t loc, const std::string& path, hid_t file_type,
                         const std::vector<std::uint64_t>& row_shape, std::uint64_t chunk_rows, int gzip,
                         const void* fill);
// Extends by `rows` and writes them (memory type mem_type, row-major contiguous).
void append_rows(const Ctx& c, hid_t dset, const std::string& path, hid_t mem_type, const void* data,
                 std::uint64_t rows, std::uint64_t first_row);
// Sets the first dimension to `rows` (for resume).
void set_rows(const Ctx& c, hid_t dset, const std::string& path, std::uint64_t rows);
// Reads rows [first, first+count) of a dataset into `out` (mem_type), all trailing dims. A chunk
// whose checksum fails is reported with the frames it holds: the rows themselves when rows are
// frames (frame < 0), else the rows of that one frame (a contacts table).
void read_rows(const Ctx& c, hid_t dset, const std::string& path, hid_t mem_type, void* out, std::uint64_t first,
               std::uint64_t count, std::int64_t frame = -1);

}  // namespace grancorr::formats::h5
