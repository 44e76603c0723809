#include "grancorr/formats/trajectory_reader.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <limits>

#include "grancorr/formats/results_file.hpp"

#include "h5.hpp"
#include "layout.hpp"

namespace grancorr::formats {

namespace L = layout;
using h5::Handle;

namespace {
struct Dset {
  Handle h;
  std::string path;
  std::uint64_t rows = 0;
  [[nodiscard]] bool valid() const { return h.valid(); }
};

std::uint64_t saturating_mul(std::uint64_t a, std::uint64_t b) {
  std::uint64_t r = 0;
  return __builtin_mul_overflow(a, b, &r) ? std::numeric_limits<std::uint64_t>::max() : r;
}

// Deflate cannot shrink data by more than 1032:1 (RFC 1951 block limits); with shuffle and a
// checksum in the pipeline a filtered chunk still holds at least 1/1100 of its bytes.
constexpr std::uint64_t max_filter_ratio = 1100;

// A grancorr results file: one of its analysis groups at the root and no /h5md. Looked up by
// name: iterating a damaged group crashes HDF5 1.10 (see elements()).
bool holds_results_groups(hid_t file) {
  if (h5::exists(file, "/h5md")) return false;
  for (const auto g : {ResultsGroup::corr, ResultsGroup::xi, ResultsGroup::aniso, ResultsGroup::forces,
                       ResultsGroup::batch, ResultsGroup::batch_run}) {
    if (h5::exists(file, "/" + std::string(group_name(g)))) return true;
  }
  return false;
}

// An SWMR reader retries a metadata read whose checksum fails (the writer may be midway), and
// HDF5 1.10 doubles its sleep after each try from 1 ns: its default 100 tries never end on a
// corrupted file (found by the fuzzer, tests/fuzz/corpus/hang-swmr-retries.h5). 20 tries wait
// about 1 ms in all, far longer than a writer's metadata flush takes to land.
constexpr unsigned swmr_read_attempts = 20;

// Opens read-only; a file being written (or whose SWMR writer was killed) opens only as an SWMR
// reader. Returns a negative id when neither works.
hid_t open_read_only(const std::string& path) {
  hid_t id = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  if (id < 0) {
    H5Eclear2(H5E_DEFAULT);
    const Handle fapl(H5Pcreate(H5P_FILE_ACCESS));
    if (!fapl.valid() || H5Pset_metadata_read_attempts(fapl, swmr_read_attempts) < 0) return H5I_INVALID_HID;
    id = H5Fopen(path.c_str(), H5F_ACC_RDONLY | H5F_ACC_SWMR_READ, fapl);
  }
  return id;
}
}  // namespace

bool is_results_file(const std::string& path) {
  h5::silence_errors();
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec) || H5Fis_hdf5(path.c_str()) <= 0) {
    H5Eclear2(H5E_DEFAULT);
    return false;
  }
  const Handle file(open_read_only(path));
  H5Eclear2(H5E_DEFAULT);
  return file.valid() && holds_results_groups(file);
}

struct TrajectoryReader::Impl {
  h5::Ctx ctx;
  std::string path;
  Handle file;
  std::int64_t n = 0;
  std::int64_t frames = 0;
  double Lx = 0, Ly = 0;
  std::vector<double> diameter, mass, offsets;
  std::vector<std::int64_t> steps;
  std::vector<double> times;
  Parameters parameters;
  Dset position, velocity, force, angular_velocity;
  Dset c_pair, c_normal, c_fn, c_ft, c_vn, c_vt;
  std::vector<std::int64_t> c_offset;  // [frames + 1]
  std::int64_t total_contacts = 0;
  std::uint64_t file_bytes = 0;

  Dset open_opt(const std::string& p) {
    Dset d;
    if (!h5::exists(file, p)) return d;
    d.h = h5::open_dataset(ctx, file, p);
    d.path = p;
    return d;
  }
  Dset open_req(const std::string& p) {
    Dset d;
    d.h = h5::open_dataset(ctx, file, p);
    d.path = p;
    return d;
  }
  // Checks rank and trailing dimensions (0 in `trailing` means "any"), returns rows.
  std::uint64_t expect_shape(Dset& d, const std::vector<std::uint64_t>& trailing) {
    const auto s = h5::shape(ctx, d.h, d.path);
    if (s.size() != trailing.size() + 1) {
      ctx.fail(d.path, "rank " + std::to_string(s.size()) + ", expected " + std::to_string(trailing.size() + 1));
    }
    for (std::size_t i = 0; i < trailing.size(); ++i) {
      if (s[i + 1] != trailing[i]) {
        ctx.fail(d.path, "dimension " + std::to_string(i + 1) + " is " + std::to_string(s[i + 1]) + ", expected " +
                             std::to_string(trailing[i]));
      }
    }
    d.rows = s[0];
    return s[0];
  }
  // Before reading `rows` rows of `per_row` values: the claim must fit the format's bounds and the
  // bytes the file really stores for the dataset, so that a few-KB file claiming billions of
  // values is refused by name instead of making us (or HDF5) allocate them. Rows not yet written
  // by a killed writer read as the fill value: two chunks of slack cover that tail.
  void check_storage(const Dset& d, std::uint64_t rows, std::uint64_t per_row) const {
    const Handle type(H5Dget_type(d.h));
    const Handle plist(H5Dget_create_plist(d.h));
    const std::uint64_t type_bytes = type.valid() ? H5Tget_size(type) : 0;
    const std::uint64_t claimed = saturating_mul(saturating_mul(rows, per_row), std::max<std::uint64_t>(type_bytes, 1));
    const std::uint64_t stored = H5Dget_storage_size(d.h);
    if (stored > file_bytes) {
      ctx.fail(d.path, "claims " + std::to_string(stored) + " bytes of storage, more than the file's " +
                           std::to_string(file_bytes) + " (corrupted?)");
    }
    std::uint64_t limit = stored;
    if (plist.valid() && H5Pget_layout(plist) == H5D_CHUNKED) {
      const int rank = H5Pget_chunk(plist, 0, nullptr);
      std::vector<hsize_t> chunk(static_cast<std::size_t>(std::max(rank, 0)));
      std::uint64_t chunk_bytes = std::max<std::uint64_t>(type_bytes, 1);
      if (rank > 0 && H5Pget_chunk(plist, rank, chunk.data()) == rank) {
        for (const auto c : chunk) chunk_bytes = saturating_mul(chunk_bytes, c);
      }
      if (H5Pget_nfilters(plist) > 0) limit = saturating_mul(stored, max_filter_ratio);
      const std::uint64_t slack = saturating_mul(chunk_bytes, 2);
      limit = limit > std::numeric_limits<std::uint64_t>::max() - slack ? std::numeric_limits<std::uint64_t>::max()
                                                                        : limit + slack;
    }
    H5Eclear2(H5E_DEFAULT);
    if (claimed > limit) {
      ctx.fail(d.path, "claims " + std::to_string(rows) + " rows (" + std::to_string(claimed) +
                           " bytes) but the file stores only " + std::to_string(stored) +
                           " bytes for it (truncated or corrupted?)");
    }
  }
  // A time-dependent dataset must hold every frame whose step is written (data come before the step).
  void require_rows(const Dset& d, std::uint64_t T) const {
    if (d.rows < T) {
      ctx.fail(d.path, std::to_string(d.rows) + " rows, fewer than the " + std::to_string(T) +
                           " frames whose step is written (corrupted?)");
    }
  }
  // frame >= 0: the rows are those of one frame (contacts tables), for the message of a bad chunk.
  std::vector<double> read_doubles(const Dset& d, std::uint64_t first, std::uint64_t rows, std::uint64_t per_row,
                                   std::int64_t frame = -1) {
    std::vector<double> v(rows * per_row);
    h5::read_rows(ctx, d.h, d.path, H5T_NATIVE_DOUBLE, v.data(), first, rows, frame);
    return v;
  }
  void check_finite(const std::vector<double>& v, const std::string& p, std::int64_t frame,
                    std::size_t per_item) const {
    for (std::size_t k = 0; k < v.size(); ++k) {
      if (!std::isfinite(v[k])) {
        ctx.fail(p, "non-finite value (" + std::to_string(v[k]) + ") at frame " + std::to_string(frame) + ", item " +
                        std::to_string(k / per_item));
      }
    }
  }
  void check_frame(std::int64_t t) const {
    if (t < 0 || t >= frames) {
      ctx.fail(L::position,
               "frame " + std::to_string(t) + " out of range (the file has " + std::to_string(frames) + " frames)");
    }
  }
  std::vector<double> per_grain(const Dset& d, const char* what, std::int64_t t, std::size_t comps) {
    if (!d.valid()) ctx.fail(what, "absent from this file");
    check_frame(t);
    auto v = read_doubles(d, static_cast<std::uint64_t>(t), 1, static_cast<std::uint64_t>(n) * comps);
    check_finite(v, d.path, t, comps);
    return v;
  }
  void validate();
};

void TrajectoryReader::Impl::validate() {
  // /h5md and its version
  {
    Handle g = h5::open_group(ctx, file, "/h5md");
    const auto v = h5::read_attr_ints(ctx, g, "/h5md", "version");
    if (v.size() != 2 || v[0] != 1 || v[1] < 1) {
      std::string got;
      for (auto x : v) got += (got.empty() ? "" : ".") + std::to_string(x);
      ctx.fail("/h5md", "H5MD version " + got + ", expected 1.1");
    }
  }
  h5::open_group(ctx, file, L::grains);
  position = open_req(std::string(L::position) + "/value");
  {
    const auto s = h5::shape(ctx, position.h, position.path);
    if (s.size() != 3 || s[2] != 2) ctx.fail(position.path, "expected shape [T][N][2] (dimension 2)");
    if (s[1] < 1) ctx.fail(position.path, "no grains");
    // Contact pairs are int32 grain indices (FORMAT.md), so no file can hold more grains.
    if (s[1] > static_cast<std::uint64_t>(std::numeric_limits<std::int32_t>::max())) {
      ctx.fail(position.path, std::to_string(s[1]) + " grains, more than the format's 32-bit grain indices allow");
    }
    n = static_cast<std::int64_t>(s[1]);
    position.rows = s[0];
  }
  const auto N = static_cast<std::uint64_t>(n);
  for (auto [p, out] : {std::pair{L::diameter, &diameter}, std::pair{L::mass, &mass}}) {
    Dset d = open_req(p);
    const auto s = h5::shape(ctx, d.h, p);
    if (s.size() != 1 || s[0] != N) ctx.fail(p, "expected shape [" + std::to_string(N) + "] (one value per grain)");
    check_storage(d, N, 1);
    *out = read_doubles(d, 0, N, 1);
    for (std::size_t i = 0; i < out->size(); ++i) {
      if (!std::isfinite((*out)[i]) || (*out)[i] <= 0.0)
        ctx.fail(p, "grain " + std::to_string(i) + ": not a positive finite value");
    }
  }
  // Box: dimension 2, edges [T][2][2] with rows (Lx, 0) and (Δ, Ly).
  {
    Handle b = h5::open_group(ctx, file, L::box);
    const auto dim = h5::read_attr(ctx, b, L::box, "dimension");
    const auto* di = std::get_if<std::int64_t>(&dim);
    if (!di || *di != 2) ctx.fail(L::box, "attribute 'dimension' must be 2");
  }
  // step and time. The writer appends a frame's data first and its step last, and every dataset
  // is filled with NaN (step with −1) where a row was extended but never written: the complete
  // frames are the leading ones whose step is written, and only trailing steps equal to the fill
  // value may follow them (a killed writer's unfinished frames). Every other inconsistency (a
  // dataset shorter than the complete frames, contact offsets beyond a column, ...) is an error.
  Dset step = open_req(std::string(L::position) + "/step");
  Dset time = open_req(std::string(L::position) + "/time");
  const auto T_step = expect_shape(step, {});
  expect_shape(time, {});
  if (T_step > static_cast<std::uint64_t>(std::numeric_limits<std::int32_t>::max())) {
    ctx.fail(step.path, std::to_string(T_step) + " frames, more than the format's 32-bit frame count allows");
  }
  check_storage(step, T_step, 1);
  steps.resize(T_step);
  h5::read_rows(ctx, step.h, step.path, H5T_NATIVE_INT64, steps.data(), 0, T_step);
  constexpr std::int64_t step_fill = -1;
  std::uint64_t T = 0;
  while (T < T_step && steps[T] != step_fill) {
    if (steps[T] < 0) ctx.fail(step.path, "frame " + std::to_string(T) + ": negative step " + std::to_string(steps[T]));
    if (T > 0 && steps[T] <= steps[T - 1]) {
      ctx.fail(step.path, "steps not strictly increasing at frame " + std::to_string(T) + " (" +
                              std::to_string(steps[T - 1]) + " then " + std::to_string(steps[T]) + ")");
    }
    ++T;
  }
  for (std::uint64_t t = T; t < T_step; ++t) {
    if (steps[t] != step_fill) {
      ctx.fail(step.path, "frame " + std::to_string(t) + ": step " + std::to_string(steps[t]) +
                              " after the unwritten step of frame " + std::to_string(T));
    }
  }
  steps.resize(T);
  require_rows(time, T);
  check_storage(time, T, 1);
  times = read_doubles(time, 0, T, 1);
  require_rows(position, T);
  check_storage(position, T, 2 * N);

  Dset edges = open_req(std::string(L::edges) + "/value");
  expect_shape(edges, {2, 2});
  require_rows(edges, T);
  if (edges.rows == 0) ctx.fail(edges.path, "no frames");
  // The box of frame 0 gives Lx and Ly even for a file without complete frames.
  const std::uint64_t T_box = std::max<std::uint64_t>(T, 1);
  check_storage(edges, T_box, 4);
  const auto e = read_doubles(edges, 0, T_box, 4);
  Lx = e[0];
  Ly = e[3];
  if (!(Lx > 0) || !(Ly > 0) || !std::isfinite(Lx) || !std::isfinite(Ly) || e[1] != 0.0) {
    ctx.fail(edges.path, "frame 0: rows must be (Lx, 0) and (offset, Ly) with Lx, Ly > 0");
  }
  for (std::uint64_t t = 0; t < T; ++t) {
    if (e[4 * t] != Lx || e[4 * t + 3] != Ly || e[4 * t + 1] != 0.0) {
      ctx.fail(edges.path, "frame " + std::to_string(t) + ": the box changes size (only the offset may change)");
    }
  }
  // Lees–Edwards offset: its own element when present, else the edges' second row.
  Dset off = open_opt(std::string(L::le_offset) + "/value");
  if (off.valid()) {
    expect_shape(off, {});
    require_rows(off, T);
    check_storage(off, T, 1);
    offsets = read_doubles(off, 0, T, 1);
  } else {
    offsets.resize(T);
    for (std::uint64_t t = 0; t < T; ++t) offsets[t] = e[4 * t + 2];
  }
  // Optional per-grain elements
  auto opt_element = [&](Dset& d, const char* group, const std::vector<std::uint64_t>& trailing) {
    d = open_opt(std::string(group) + "/value");
    if (!d.valid()) return;
    expect_shape(d, trailing);
    require_rows(d, T);
    std::uint64_t per_row = 1;
    for (const auto x : trailing) per_row = saturating_mul(per_row, x);
    check_storage(d, T, per_row);
  };
  opt_element(velocity, L::velocity, {N, 2});
  opt_element(force, L::force, {N, 2});
  opt_element(angular_velocity, L::angular_velocity, {N});
  // Contacts
  if (h5::exists(file, L::contacts)) {
    const std::string c = L::contacts;
    Dset o = open_req(c + "/offset");
    const auto rows = expect_shape(o, {});
    if (rows < T + 1) {
      ctx.fail(o.path, std::to_string(rows) + " entries, but the " + std::to_string(T) +
                           " frames whose step is written need " + std::to_string(T + 1) + " (corrupted?)");
    }
    check_storage(o, T + 1, 1);
    c_offset.resize(T + 1);
    h5::read_rows(ctx, o.h, o.path, H5T_NATIVE_INT64, c_offset.data(), 0, T + 1);
    c_pair = open_req(c + "/pair");
    expect_shape(c_pair, {2});
    {
      Handle t(H5Dget_type(c_pair.h));
      if (H5Tget_class(t) != H5T_INTEGER) ctx.fail(c_pair.path, "grain indices must be integers");
    }
    c_normal = open_req(c + "/normal");
    c_fn = open_req(c + "/force_normal");
    c_ft = open_opt(c + "/force_tangential");
    c_vn = open_opt(c + "/velocity_normal_pre");
    c_vt = open_opt(c + "/velocity_tangential_pre");
    if (c_vn.valid() != c_vt.valid())
      ctx.fail(c + "/velocity_tangential_pre", "present without its normal partner, or vice versa");
    if (c_offset[0] != 0) ctx.fail(o.path, "must start at 0");
    for (std::uint64_t t = 0; t < T; ++t) {
      if (c_offset[t + 1] < c_offset[t]) ctx.fail(o.path, "decreases at frame " + std::to_string(t));
    }
    total_contacts = c_offset[T];
    // Columns are appended one after another, so a killed writer may leave more rows in one than
    // in another, but only beyond the complete frames: each column holds every row they own.
    const auto K = static_cast<std::uint64_t>(total_contacts);
    auto column = [&](Dset& d, const std::vector<std::uint64_t>& trailing, std::uint64_t per_row) {
      if (!d.valid()) return;
      expect_shape(d, trailing);
      if (d.rows < K) {
        ctx.fail(d.path, std::to_string(d.rows) + " rows, but the " + std::to_string(T) + " complete frames own " +
                             std::to_string(K) + " contacts (" + o.path + "; corrupted?)");
      }
      check_storage(d, K, per_row);
    };
    column(c_pair, {2}, 2);
    column(c_normal, {2}, 2);
    column(c_fn, {}, 1);
    column(c_ft, {}, 1);
    column(c_vn, {}, 1);
    column(c_vt, {}, 1);
  }
  // Observables (optional) are per-frame data too.
  if (h5::exists(file, L::observables)) {
    Dset st = open_opt(std::string(L::observables) + "/stress/value");
    if (st.valid()) {
      expect_shape(st, {2, 2});
      require_rows(st, T);
      check_storage(st, T, 4);
    }
    for (const char* name : scalar_observables) {
      Dset d = open_opt(std::string(L::observables) + "/" + name + "/value");
      if (!d.valid()) continue;
      expect_shape(d, {});
      require_rows(d, T);
      check_storage(d, T, 1);
    }
  }
  frames = static_cast<std::int64_t>(T);
  for (std::uint64_t t = 0; t < T; ++t) {
    if (!std::isfinite(times[t])) ctx.fail(time.path, "non-finite time at frame " + std::to_string(t));
    if (!(offsets[t] >= 0.0) || !(offsets[t] <= Lx)) {
      ctx.fail(off.valid() ? off.path : edges.path,
               "frame " + std::to_string(t) + ": offset " + std::to_string(offsets[t]) + " outside [0, Lx)");
    }
  }
  // Parameters (optional group: a user's own file may not have one)
  if (h5::exists(file, L::parameters)) {
    Handle g = h5::open_group(ctx, file, L::parameters);
    for (const auto& name : h5::attr_names(g)) parameters[name] = h5::read_attr(ctx, g, L::parameters, name);
  }
}

TrajectoryReader::TrajectoryReader(const std::string& path) : impl_(std::make_unique<Impl>()) {
  h5::silence_errors();
  auto& m = *impl_;
  m.ctx.file = path;
  m.path = path;
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) m.ctx.fail("", "no such file");
  if (std::filesystem::is_directory(path, ec)) m.ctx.fail("", "is a directory, not a trajectory file");
  const htri_t is = H5Fis_hdf5(path.c_str());
  if (is == 0) m.ctx.fail("", "not an HDF5 file");
  if (is < 0) m.ctx.fail("", "cannot read the file: " + h5::last_error());
  m.file_bytes = std::filesystem::file_size(path, ec);
  m.file = Handle(m.ctx.check(open_read_only(path), "", "cannot open (truncated or corrupted HDF5 file?)"));
  if (holds_results_groups(m.file)) m.ctx.fail("", "a results file, not a trajectory");
  m.validate();
}

TrajectoryReader::~TrajectoryReader() = default;
TrajectoryReader::TrajectoryReader(TrajectoryReader&&) noexcept = default;
TrajectoryReader& TrajectoryReader::operator=(TrajectoryReader&&) noexcept = default;

const std::string& TrajectoryReader::path() const noexcept { return impl_->path; }
std::int64_t TrajectoryReader::grains() const noexcept { return impl_->n; }
std::int64_t TrajectoryReader::frames() const noexcept { return impl_->frames; }
double TrajectoryReader::Lx() const noexcept { return impl_->Lx; }
double TrajectoryReader::Ly() const noexcept { return impl_->Ly; }
const std::vector<double>& TrajectoryReader::diameter() const noexcept { return impl_->diameter; }
const std::vector<double>& TrajectoryReader::mass() const noexcept { return impl_->mass; }
const Parameters& TrajectoryReader::parameters() const noexcept { return impl_->parameters; }
const std::vector<std::int64_t>& TrajectoryReader::steps() const noexcept { return impl_->steps; }
const std::vector<double>& TrajectoryReader::times() const noexcept { return impl_->times; }
std::int64_t TrajectoryReader::total_contacts() const noexcept { return impl_->total_contacts; }

bool TrajectoryReader::has(Element e) const noexcept {
  const auto& m = *impl_;
  switch (e) {
    case Element::velocity:
      return m.velocity.valid();
    case Element::force:
      return m.force.valid();
    case Element::angular_velocity:
      return m.angular_velocity.valid();
    case Element::contacts:
      return m.c_pair.valid();
    case Element::contact_velocities:
      return m.c_vn.valid();
    case Element::observables:
      return has_observable("temperature") || has_observable("stress");
  }
  return false;
}

bool TrajectoryReader::frictional() const noexcept { return impl_->angular_velocity.valid() || impl_->c_ft.valid(); }

std::optional<double> TrajectoryReader::parameter(const std::string& name) const {
  const auto it = impl_->parameters.find(name);
  if (it == impl_->parameters.end()) return std::nullopt;
  if (const auto* d = std::get_if<double>(&it->second)) return *d;
  if (const auto* i = std::get_if<std::int64_t>(&it->second)) return static_cast<double>(*i);
  impl_->ctx.fail(std::string(L::parameters) + "@" + name, "expected a number");
}

double TrajectoryReader::require_parameter(const std::string& name) const {
  const auto v = parameter(name);
  if (!v) impl_->ctx.fail(std::string(L::parameters) + "@" + name, "missing run parameter (needed by this analysis)");
  if (!std::isfinite(*v)) impl_->ctx.fail(std::string(L::parameters) + "@" + name, "not finite");
  return *v;
}

std::string TrajectoryReader::author() const {
  const auto& m = *impl_;
  if (!h5::exists(m.file, "/h5md/author")) return "";
  Handle g = h5::open_group(m.ctx, m.file, "/h5md/author");
  if (!h5::has_attr(g, "name")) return "";
  const auto v = h5::read_attr(m.ctx, g, "/h5md/author", "name");
  const auto* s = std::get_if<std::string>(&v);
  return s ? *s : "";
}

std::string TrajectoryReader::creator() const {
  const auto& m = *impl_;
  if (!h5::exists(m.file, "/h5md/creator")) return "";
  Handle g = h5::open_group(m.ctx, m.file, "/h5md/creator");
  std::string out;
  for (const char* a : {"name", "version"}) {
    if (!h5::has_attr(g, a)) continue;
    const auto v = h5::read_attr(m.ctx, g, "/h5md/creator", a);
    if (const auto* s = std::get_if<std::string>(&v)) out += (out.empty() ? "" : " ") + *s;
  }
  return out;
}

double TrajectoryReader::offset(std::int64_t frame) const {
  impl_->check_frame(frame);
  return impl_->offsets[static_cast<std::size_t>(frame)];
}

LeesEdwardsBox TrajectoryReader::box(std::int64_t frame) const {
  // An offset of exactly Lx (allowed on reading: another writer's rounding) means 0.
  double d = offset(frame);
  if (d >= impl_->Lx) d = 0.0;
  return {impl_->Lx, impl_->Ly, d};
}

std::vector<double> TrajectoryReader::position(std::int64_t frame) const {
  return impl_->per_grain(impl_->position, L::position, frame, 2);
}
std::vector<double> TrajectoryReader::velocity(std::int64_t frame) const {
  return impl_->per_grain(impl_->velocity, L::velocity, frame, 2);
}
std::vector<double> TrajectoryReader::force(std::int64_t frame) const {
  return impl_->per_grain(impl_->force, L::force, frame, 2);
}
std::vector<double> TrajectoryReader::angular_velocity(std::int64_t frame) const {
  return impl_->per_grain(impl_->angular_velocity, L::angular_velocity, frame, 1);
}

std::vector<double> TrajectoryReader::positions(std::int64_t first, std::int64_t count) const {
  auto& m = *impl_;
  if (count < 0 || first < 0 || first + count > m.frames) {
    m.ctx.fail(m.position.path, "frames " + std::to_string(first) + ":" + std::to_string(first + count) +
                                    " outside the file's " + std::to_string(m.frames));
  }
  auto v = m.read_doubles(m.position, static_cast<std::uint64_t>(first), static_cast<std::uint64_t>(count),
                          2 * static_cast<std::uint64_t>(m.n));
  m.check_finite(v, m.position.path, first, 2 * static_cast<std::size_t>(m.n));
  return v;
}

std::int64_t TrajectoryReader::contact_count(std::int64_t frame) const {
  const auto& m = *impl_;
  if (!m.c_pair.valid()) m.ctx.fail(L::contacts, "absent from this file");
  m.check_frame(frame);
  const auto t = static_cast<std::size_t>(frame);
  return m.c_offset[t + 1] - m.c_offset[t];
}

FrameContacts TrajectoryReader::contacts(std::int64_t frame, bool with_velocities) const {
  auto& m = *impl_;
  const std::int64_t K = contact_count(frame);
  const auto first = static_cast<std::uint64_t>(m.c_offset[static_cast<std::size_t>(frame)]);
  const auto k = static_cast<std::uint64_t>(K);
  FrameContacts c;
  c.pair.resize(2 * k);
  h5::read_rows(m.ctx, m.c_pair.h, m.c_pair.path, H5T_NATIVE_INT32, c.pair.data(), first, k, frame);
  for (std::uint64_t r = 0; r < k; ++r) {
    const auto i = c.pair[2 * r], j = c.pair[2 * r + 1];
    if (i < 0 || j < 0 || i >= m.n || j >= m.n || i == j) {
      m.ctx.fail(m.c_pair.path, "frame " + std::to_string(frame) + ", contact " + std::to_string(r) + ": grain pair (" +
                                    std::to_string(i) + ", " + std::to_string(j) + ") invalid for " +
                                    std::to_string(m.n) + " grains");
    }
  }
  c.normal = m.read_doubles(m.c_normal, first, k, 2, frame);
  m.check_finite(c.normal, m.c_normal.path, frame, 2);
  c.force_normal = m.read_doubles(m.c_fn, first, k, 1, frame);
  m.check_finite(c.force_normal, m.c_fn.path, frame, 1);
  for (std::uint64_t r = 0; r < k; ++r) {
    if (c.force_normal[r] < 0.0) {
      m.ctx.fail(m.c_fn.path,
                 "frame " + std::to_string(frame) + ", contact " + std::to_string(r) + ": negative normal force");
    }
  }
  if (m.c_ft.valid()) {
    c.force_tangential = m.read_doubles(m.c_ft, first, k, 1, frame);
    m.check_finite(c.force_tangential, m.c_ft.path, frame, 1);
  }
  if (with_velocities) {
    if (!m.c_vn.valid()) m.ctx.fail(std::string(L::contacts) + "/velocity_normal_pre", "absent from this file");
    c.velocity_normal_pre = m.read_doubles(m.c_vn, first, k, 1, frame);
    m.check_finite(c.velocity_normal_pre, m.c_vn.path, frame, 1);
    c.velocity_tangential_pre = m.read_doubles(m.c_vt, first, k, 1, frame);
    m.check_finite(c.velocity_tangential_pre, m.c_vt.path, frame, 1);
  }
  return c;
}

bool TrajectoryReader::has_observable(const std::string& name) const {
  return h5::exists(impl_->file, std::string(L::observables) + "/" + name + "/value");
}

std::vector<double> TrajectoryReader::observable(const std::string& name, std::int64_t first,
                                                 std::int64_t count) const {
  auto& m = *impl_;
  const std::string p = std::string(L::observables) + "/" + name + "/value";
  Dset d = m.open_req(p);
  const auto s = h5::shape(m.ctx, d.h, p);
  if (s.size() != 1) m.ctx.fail(p, "expected a scalar series [T]");
  if (first < 0 || count < 0 || first + count > m.frames || static_cast<std::uint64_t>(first + count) > s[0]) {
    m.ctx.fail(p, "frames " + std::to_string(first) + ":" + std::to_string(first + count) + " outside the file's " +
                      std::to_string(m.frames));
  }
  auto v = m.read_doubles(d, static_cast<std::uint64_t>(first), static_cast<std::uint64_t>(count), 1);
  m.check_finite(v, p, first, 1);
  return v;
}

std::vector<double> TrajectoryReader::stress(std::int64_t first, std::int64_t count) const {
  auto& m = *impl_;
  const std::string p = std::string(L::observables) + "/stress/value";
  Dset d = m.open_req(p);
  if (first < 0 || count < 0 || first + count > m.frames) {
    m.ctx.fail(p, "frames " + std::to_string(first) + ":" + std::to_string(first + count) + " outside the file's " +
                      std::to_string(m.frames));
  }
  auto v = m.read_doubles(d, static_cast<std::uint64_t>(first), static_cast<std::uint64_t>(count), 4);
  m.check_finite(v, p, first, 4);
  return v;
}

std::vector<ElementInfo> TrajectoryReader::elements() const {
  // The layout's datasets, found by name. Not a walk of every group (H5Ovisit): HDF5 1.10.8 frees
  // garbage and crashes when it iterates a group whose link message is damaged, while a lookup
  // by name fails cleanly (found by the fuzzer: tests/fuzz/corpus/crash-iterate-damaged-group*).
  // Datasets that other writers add beside the layout are therefore not listed.
  std::vector<std::string> paths = {L::diameter, L::mass};
  for (const char* g : {L::position, L::edges, L::le_offset, L::velocity, L::force, L::angular_velocity}) {
    paths.push_back(std::string(g) + "/value");
  }
  paths.push_back(std::string(L::position) + "/step");
  paths.push_back(std::string(L::position) + "/time");
  for (const char* c : {"offset", "pair", "normal", "force_normal", "force_tangential", "velocity_normal_pre",
                        "velocity_tangential_pre"}) {
    paths.push_back(std::string(L::contacts) + "/" + c);
  }
  for (const char* o : scalar_observables) paths.push_back(std::string(L::observables) + "/" + o + "/value");
  paths.push_back(std::string(L::observables) + "/stress/value");
  std::sort(paths.begin(), paths.end());
  std::vector<ElementInfo> out;
  for (const auto& p : paths) {
    if (!h5::exists(impl_->file, p)) continue;
    const Handle d = h5::open_dataset(impl_->ctx, impl_->file, p);
    ElementInfo e;
    e.path = p;
    e.shape = h5::shape(impl_->ctx, d, p);
    e.type = h5::type_name(d);
    e.storage_bytes = H5Dget_storage_size(d);
    out.push_back(std::move(e));
  }
  return out;
}

}  // namespace grancorr::formats
