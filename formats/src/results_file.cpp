#include "grancorr/formats/results_file.hpp"

#include <fcntl.h>
#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <chrono>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <filesystem>
#include <set>

#include "grancorr/formats/version.hpp"
#include "h5.hpp"
#include "results_io.hpp"

namespace grancorr::formats {

namespace fs = std::filesystem;
using h5::Handle;

std::string_view group_name(ResultsGroup g) noexcept {
  switch (g) {
    case ResultsGroup::corr:
      return "corr";
    case ResultsGroup::xi:
      return "xi";
    case ResultsGroup::aniso:
      return "aniso";
    case ResultsGroup::forces:
      return "forces";
    case ResultsGroup::batch:
      return "batch";
    case ResultsGroup::batch_run:
      return "batch_run";
  }
  return "";
}

std::optional<ResultsGroup> results_group(std::string_view name) noexcept {
  for (const ResultsGroup g : {ResultsGroup::corr, ResultsGroup::xi, ResultsGroup::aniso, ResultsGroup::forces,
                               ResultsGroup::batch, ResultsGroup::batch_run})
    if (group_name(g) == name) return g;
  return std::nullopt;
}

namespace {
// What a missing group means, and the subcommand that writes it.
const char* missing_text(ResultsGroup g) {
  switch (g) {
    case ResultsGroup::corr:
      return "no correlation results in this file (run `grancorr-analyze corr` first)";
    case ResultsGroup::xi:
      return "no correlation lengths in this file (run `grancorr-analyze xi` first)";
    case ResultsGroup::aniso:
      return "no anisotropy results in this file (run `grancorr-analyze aniso` first)";
    case ResultsGroup::forces:
      return "no force statistics in this file (run `grancorr-analyze forces` first)";
    case ResultsGroup::batch:
      return "no batch table in this file (run `grancorr-analyze batch` first)";
    case ResultsGroup::batch_run:
      return "no batch record in this file (run `grancorr-analyze batch` first)";
  }
  return "missing";
}

std::string group_path(ResultsGroup g) { return "/" + std::string(group_name(g)); }
}  // namespace

InputIdentity InputIdentity::of(const std::string& path) {
  std::error_code ec;
  InputIdentity id;
  id.path = fs::absolute(path, ec).string();
  if (ec) id.path = path;
  const auto size = fs::file_size(path, ec);
  if (ec) throw FormatError(path, "", "no such file");
  id.size = size;
  const auto mtime = fs::last_write_time(path, ec);
  if (ec) throw FormatError(path, "", "cannot read modification time");
  id.mtime_ns = std::chrono::duration_cast<std::chrono::nanoseconds>(mtime.time_since_epoch()).count();
  return id;
}

namespace {
std::string utc_now() {
  const std::time_t t = std::time(nullptr);
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return buf;
}

std::string parent_of(const std::string& p) {
  const auto slash = p.find_last_of('/');
  return (slash == std::string::npos || slash == 0) ? "/" : p.substr(0, slash);
}
}  // namespace

void remove_stale_temporaries(const std::string& dir, const std::string& prefix) {
  std::error_code ec;
  for (fs::directory_iterator it(dir.empty() ? "." : dir, ec), end; !ec && it != end; it.increment(ec)) {
    const std::string name = it->path().filename().string();
    if (name.size() <= prefix.size() || name.compare(0, prefix.size(), prefix) != 0) continue;
    const char* first = name.data() + prefix.size();
    const char* last = name.data() + name.size();
    pid_t pid = 0;
    const auto [p, err] = std::from_chars(first, last, pid);
    if (err != std::errc() || p != last || pid <= 0 || pid == ::getpid()) continue;
    if (::kill(pid, 0) == 0 || errno != ESRCH) continue;
    std::error_code rm;
    fs::remove_all(it->path(), rm);
  }
}

namespace {
// The core driver's buffer, allocated through these callbacks so that it outlives H5Fclose: the
// image taken after the close has the final superblock (HDF5 1.10.8's H5Fget_file_image returns a
// version-3 superblock whose checksum no longer matches it).
struct MemoryImage {
  void* data = nullptr;
  std::size_t size = 0;
  void* kept = nullptr;  // the buffer of the closed file
  MemoryImage() = default;
  MemoryImage(const MemoryImage&) = delete;
  MemoryImage& operator=(const MemoryImage&) = delete;
  ~MemoryImage() { std::free(kept); }
};

H5FD_file_image_callbacks_t image_callbacks(MemoryImage* image) {
  H5FD_file_image_callbacks_t cb{};
  cb.image_malloc = [](std::size_t n, H5FD_file_image_op_t, void* u) -> void* {
    auto* i = static_cast<MemoryImage*>(u);
    i->data = std::malloc(n);
    i->size = i->data ? n : 0;
    return i->data;
  };
  cb.image_memcpy = [](void* dst, const void* src, std::size_t n, H5FD_file_image_op_t, void*) -> void* {
    return std::memcpy(dst, src, n);
  };
  cb.image_realloc = [](void* p, std::size_t n, H5FD_file_image_op_t, void* u) -> void* {
    auto* i = static_cast<MemoryImage*>(u);
    void* q = std::realloc(p, n);
    if (q) {
      i->data = q;
      i->size = n;
    }
    return q;
  };
  cb.image_free = [](void* p, H5FD_file_image_op_t op, void* u) -> herr_t {
    auto* i = static_cast<MemoryImage*>(u);
    if (op == H5FD_FILE_IMAGE_OP_FILE_CLOSE && p == i->data) {
      std::free(i->kept);
      i->kept = p;
    } else {
      std::free(p);
    }
    if (p == i->data) i->data = nullptr;
    return 0;
  };
  cb.udata_copy = [](void* u) -> void* { return u; };  // one image, shared by the property lists
  cb.udata_free = [](void*) -> herr_t { return 0; };
  cb.udata = image;
  return cb;
}

// Writes all of `bytes` to fd; false with errno set on failure (EFBIG, ENOSPC, EIO, ...).
bool write_all(int fd, const unsigned char* bytes, std::size_t size) {
  std::size_t done = 0;
  while (done < size) {
    const ssize_t n = ::write(fd, bytes + done, size - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) return false;
    done += static_cast<std::size_t>(n);
  }
  return ::fsync(fd) == 0;
}
}  // namespace

// The results are built in memory (HDF5's core driver, no backing store) and written to the
// temporary file in one piece at commit(): HDF5 never sees a failing write (1.10.8 crashes in
// H5Ocopy when the disk fills), and a full disk is one checked write() that fails cleanly.
struct ResultsWriter::Impl {
  h5::Ctx ctx;
  std::string target;
  std::string temp;
  int temp_fd = -1;
  Mode mode;
  MemoryImage memory;  // before `file`: outlives its close
  Handle file;
  bool committed = false;

  void ensure_parent(const std::string& dataset) {
    const std::string parent = parent_of(dataset);
    if (parent != "/" && !h5::exists(file, parent)) h5::create_group(ctx, file, parent);
    if (h5::exists(file, dataset)) ctx.check(H5Ldelete(file, dataset.c_str(), H5P_DEFAULT), dataset, "cannot replace");
  }
  void copy_kept_groups();
  std::size_t close_into_memory();
  void discard() noexcept {
    file.reset();
    if (temp_fd >= 0) ::close(temp_fd);
    temp_fd = -1;
    ::unlink(temp.c_str());
  }
};

ResultsWriter::ResultsWriter(const std::string& path, Mode mode) : impl_(std::make_unique<Impl>()) {
  h5::silence_errors();
  auto& m = *impl_;
  m.ctx.file = path;
  m.target = path;
  m.mode = mode;
  const fs::path dir = fs::path(path).parent_path().empty() ? fs::path(".") : fs::path(path).parent_path();
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) m.ctx.fail("", "output directory " + dir.string() + " does not exist");
  if (mode == Mode::update && fs::exists(path, ec)) {
    const htri_t is = H5Fis_hdf5(path.c_str());
    if (is <= 0) m.ctx.fail("", "exists but is not an HDF5 results file (refusing to overwrite it)");
  }
  {
    const fs::path t(path);
    remove_stale_temporaries(t.parent_path().string(), t.filename().string() + ".tmp.");
  }
  // The temporary file sits beside the target so that the final rename is atomic; it is created
  // now so that an unwritable place is found before the analysis, not after.
  m.temp = path + ".tmp." + std::to_string(::getpid());
  m.temp_fd = ::open(m.temp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0666);
  if (m.temp_fd < 0) m.ctx.fail("", "cannot create the temporary file " + m.temp + ": " + std::strerror(errno));
  Handle fapl(H5Pcreate(H5P_FILE_ACCESS));
  H5Pset_libver_bounds(fapl, H5F_LIBVER_V110, H5F_LIBVER_V110);
  auto callbacks = image_callbacks(&m.memory);
  if (H5Pset_fapl_core(fapl, std::size_t{1} << 16, 0) < 0 || H5Pset_file_image_callbacks(fapl, &callbacks) < 0) {
    m.discard();
    m.ctx.fail("", "cannot set up the results in memory: " + h5::last_error());
  }
  m.file = Handle(H5Fcreate(m.temp.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, fapl));
  if (!m.file.valid()) {
    const std::string e = h5::last_error();
    m.discard();
    m.ctx.fail("", "cannot create the results in memory: " + e);
  }
}

ResultsWriter::~ResultsWriter() {
  if (!impl_->committed) impl_->discard();
}

const std::string& ResultsWriter::path() const noexcept { return impl_->target; }

void ResultsWriter::begin_group(const std::string& name, const Provenance& p) {
  auto& m = *impl_;
  const std::string g = name.front() == '/' ? name : "/" + name;
  if (h5::exists(m.file, g)) m.ctx.check(H5Ldelete(m.file, g.c_str(), H5P_DEFAULT), g, "cannot replace group");
  h5::create_group(m.ctx, m.file, g);
  const std::string pg = g + "/provenance";
  Handle prov = h5::create_group(m.ctx, m.file, pg);
  h5::write_attr(m.ctx, prov, "analysis", p.analysis);
  h5::write_attr(m.ctx, prov, "command_line", p.command_line);
  h5::write_attr(m.ctx, prov, "options", p.options_json);
  h5::write_attr(m.ctx, prov, "grancorr_version", std::string(version()));
  h5::write_attr(m.ctx, prov, "grancorr_revision", std::string(source_revision()));
  h5::write_attr(m.ctx, prov, "created_utc", utc_now());
  std::vector<std::string> paths;
  std::vector<std::int64_t> sizes, mtimes;
  for (const auto& in : p.inputs) {
    paths.push_back(in.path);
    sizes.push_back(static_cast<std::int64_t>(in.size));
    mtimes.push_back(in.mtime_ns);
  }
  h5::write_strings(m.ctx, m.file, pg + "/input_path", paths);
  h5::write_dataset(m.ctx, m.file, pg + "/input_size", H5T_STD_I64LE, H5T_NATIVE_INT64, sizes.data(), {sizes.size()});
  h5::write_dataset(m.ctx, m.file, pg + "/input_mtime_ns", H5T_STD_I64LE, H5T_NATIVE_INT64, mtimes.data(),
                    {mtimes.size()});
}

namespace {
void check_size(const h5::Ctx& c, const std::string& p, std::size_t n, const std::vector<std::uint64_t>& shape) {
  std::uint64_t want = 1;
  for (auto s : shape) want *= s;
  if (want != n) c.fail(p, "data size " + std::to_string(n) + " does not match its shape");
}
}  // namespace

void ResultsWriter::write(const std::string& dataset, const std::vector<double>& data,
                          const std::vector<std::uint64_t>& shape) {
  auto& m = *impl_;
  check_size(m.ctx, dataset, data.size(), shape);
  m.ensure_parent(dataset);
  h5::write_dataset(m.ctx, m.file, dataset, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, data.data(), shape);
}

void ResultsWriter::write(const std::string& dataset, const std::vector<std::int64_t>& data,
                          const std::vector<std::uint64_t>& shape) {
  auto& m = *impl_;
  check_size(m.ctx, dataset, data.size(), shape);
  m.ensure_parent(dataset);
  h5::write_dataset(m.ctx, m.file, dataset, H5T_STD_I64LE, H5T_NATIVE_INT64, data.data(), shape);
}

void ResultsWriter::write_strings(const std::string& dataset, const std::vector<std::string>& data) {
  auto& m = *impl_;
  m.ensure_parent(dataset);
  h5::write_strings(m.ctx, m.file, dataset, data);
}

void ResultsWriter::attribute(const std::string& object, const std::string& name, const ParameterValue& value) {
  auto& m = *impl_;
  if (!h5::exists(m.file, object) && object != "/") h5::create_group(m.ctx, m.file, object);
  Handle o(m.ctx.check(H5Oopen(m.file, object.c_str(), H5P_DEFAULT), object, "cannot open"));
  h5::write_attr(m.ctx, o, name, value);
}

// Update: bring over every top-level group of the existing file that this writer did not replace.
void ResultsWriter::Impl::copy_kept_groups() {
  std::error_code ec;
  if (mode != Mode::update || !fs::exists(target, ec)) return;
  Handle old(H5Fopen(target.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT));
  if (!old.valid()) ctx.fail("", "cannot reopen the existing results to keep them: " + h5::last_error());
  for (const auto& n : h5::link_names(ctx, old, "/")) {
    if (h5::exists(file, "/" + n)) continue;
    ctx.check(H5Ocopy(old, n.c_str(), file, n.c_str(), H5P_DEFAULT, H5P_DEFAULT), "/" + n,
              "cannot copy the existing result");
  }
}

// Closes the file and returns the size of its image in `memory.kept`.
std::size_t ResultsWriter::Impl::close_into_memory() {
  ctx.check(H5Fflush(file, H5F_SCOPE_GLOBAL), "", "cannot flush");
  // The end of allocated space: closing may only give space back, never take more.
  const ssize_t eoa = H5Fget_file_image(file, nullptr, 0);
  ctx.check(static_cast<hid_t>(eoa), "", "cannot take the size of the results");
  const herr_t closed = H5Fclose(file.release());  // closed, or failed to: never closed again
  ctx.check(closed, "", "cannot close the results");
  if (!memory.kept) ctx.fail("", "the results were not kept in memory");
  return std::min(static_cast<std::size_t>(eoa), memory.size);
}

void ResultsWriter::commit() {
  auto& m = *impl_;
  if (m.committed) return;
  try {
    m.copy_kept_groups();
    const std::size_t size = m.close_into_memory();
    if (!write_all(m.temp_fd, static_cast<const unsigned char*>(m.memory.kept), size)) {
      const int err = errno;
      m.ctx.fail("", "cannot write the results to " + m.temp + ": " + std::strerror(err) +
                         " (the previous file is unchanged)");
    }
    const int closed = ::close(m.temp_fd);
    m.temp_fd = -1;
    if (closed != 0) m.ctx.fail("", "cannot write the results to " + m.temp + ": " + std::strerror(errno));
    std::error_code ec;
    fs::rename(m.temp, m.target, ec);
    if (ec) m.ctx.fail("", "cannot rename the temporary file into place: " + ec.message());
  } catch (...) {
    m.discard();
    throw;
  }
  m.committed = true;
}

// ---------------------------------------------------------------------------------------------

struct ResultsReader::Impl {
  h5::Ctx ctx;
  Handle file;
};

ResultsReader::ResultsReader(const std::string& path) : impl_(std::make_unique<Impl>()) {
  h5::silence_errors();
  auto& m = *impl_;
  m.ctx.file = path;
  std::error_code ec;
  if (!fs::exists(path, ec)) m.ctx.fail("", "no such file");
  if (H5Fis_hdf5(path.c_str()) <= 0) m.ctx.fail("", "not an HDF5 file");
  m.file = Handle(m.ctx.check(H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), "", "cannot open"));
}

ResultsReader::~ResultsReader() = default;

const std::string& ResultsReader::path() const noexcept { return impl_->ctx.file; }

bool ResultsReader::has(ResultsGroup group) const { return exists(group_path(group)); }

void ResultsReader::require(ResultsGroup group) const {
  if (!has(group)) impl_->ctx.fail(group_path(group), missing_text(group));
}

Provenance ResultsReader::provenance(ResultsGroup group) const { return provenance(group_path(group)); }

const h5::Ctx& detail::ResultsAccess::ctx(const ResultsReader& r) { return r.impl_->ctx; }
hid_t detail::ResultsAccess::file(const ResultsReader& r) { return r.impl_->file; }

bool ResultsReader::exists(const std::string& object) const { return h5::exists(impl_->file, object); }

DatasetValues ResultsReader::read(const std::string& dataset) const {
  auto& m = *impl_;
  Handle d = h5::open_dataset(m.ctx, m.file, dataset);
  DatasetValues v;
  v.shape = h5::shape(m.ctx, d, dataset);
  std::uint64_t n = 1;
  for (auto s : v.shape) n *= s;
  v.data.resize(n);
  if (n > 0)
    m.ctx.check(H5Dread(d, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data.data()), dataset, "cannot read");
  return v;
}

std::vector<std::string> ResultsReader::read_strings(const std::string& dataset) const {
  return h5::read_strings(impl_->ctx, impl_->file, dataset);
}

ParameterValue ResultsReader::attribute(const std::string& object, const std::string& name) const {
  auto& m = *impl_;
  if (!h5::exists(m.file, object) && object != "/") m.ctx.fail(object, "missing");
  Handle o(m.ctx.check(H5Oopen(m.file, object.c_str(), H5P_DEFAULT), object, "cannot open"));
  return h5::read_attr(m.ctx, o, object, name);
}

Provenance ResultsReader::provenance(const std::string& group) const {
  const std::string g = group.front() == '/' ? group : "/" + group;
  const std::string pg = g + "/provenance";
  Provenance p;
  auto str = [&](const char* name) {
    const auto v = attribute(pg, name);
    const auto* s = std::get_if<std::string>(&v);
    return s ? *s : std::string();
  };
  p.analysis = str("analysis");
  p.command_line = str("command_line");
  p.options_json = str("options");
  const auto paths = read_strings(pg + "/input_path");
  const auto sizes = read(pg + "/input_size").data;
  const auto mtimes = read(pg + "/input_mtime_ns").data;
  for (std::size_t i = 0; i < paths.size() && i < sizes.size() && i < mtimes.size(); ++i) {
    // int64 through double loses nothing for sizes < 2^53; mtimes in ns need the exact integer.
    p.inputs.push_back({paths[i], static_cast<std::uint64_t>(sizes[i]), 0});
  }
  // Re-read the mtimes exactly as integers.
  {
    auto& m = *impl_;
    Handle d = h5::open_dataset(m.ctx, m.file, pg + "/input_mtime_ns");
    std::vector<std::int64_t> mt(mtimes.size());
    if (!mt.empty()) {
      m.ctx.check(H5Dread(d, H5T_NATIVE_INT64, H5S_ALL, H5S_ALL, H5P_DEFAULT, mt.data()), pg, "cannot read");
    }
    for (std::size_t i = 0; i < p.inputs.size(); ++i) p.inputs[i].mtime_ns = mt[i];
  }
  return p;
}

}  // namespace grancorr::formats
