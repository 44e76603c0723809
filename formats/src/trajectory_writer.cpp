#include "grancorr/formats/trajectory_writer.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <limits>

#include "grancorr/formats/version.hpp"
#include "h5.hpp"
#include "layout.hpp"

namespace grancorr::formats {

namespace L = layout;
using h5::Handle;

// One extendible dataset and how many rows it holds.
struct Series {
  Handle dset;
  std::string path;
  std::uint64_t rows = 0;
};

struct TrajectoryWriter::Impl {
  h5::Ctx ctx;
  std::string path;
  WriterOptions opt;
  std::int64_t n = 0;
  double Lx = 0.0, Ly = 0.0;
  Handle file;
  // Time-dependent elements. step/time are datasets of position, hard-linked everywhere else.
  Series step, time, edges, position, offset, velocity, force, angular_velocity;
  Series c_offset, c_pair, c_normal, c_fn, c_ft, c_vn, c_vt;
  Series stress;
  std::vector<Series> scalars;
  std::int64_t frames = 0;
  std::int64_t last_step = 0;
  std::int64_t contacts = 0;
  int since_flush = 0;
  bool closed = false;

  [[nodiscard]] bool wants(Element e) const { return has(opt.elements, e); }
  [[nodiscard]] hid_t real_type() const { return opt.single_precision ? H5T_IEEE_F32LE : H5T_IEEE_F64LE; }

  Series make(const std::string& p, hid_t type, const std::vector<std::uint64_t>& row_shape, std::uint64_t chunk_rows) {
    // Floating data are filled with NaN so that a torn (unflushed) frame read after a crash is
    // reported as non-finite rather than read as zeros.
    const double nan = std::numeric_limits<double>::quiet_NaN();
    const float nanf = std::numeric_limits<float>::quiet_NaN();
    const std::int64_t minus_one = -1;
    const void* fill = nullptr;
    if (H5Tequal(type, H5T_IEEE_F64LE) > 0)
      fill = &nan;
    else if (H5Tequal(type, H5T_IEEE_F32LE) > 0)
      fill = &nanf;
    else if (H5Tequal(type, H5T_STD_I64LE) > 0)
      fill = &minus_one;
    return Series{h5::create_extendible(ctx, file, p, type, row_shape, chunk_rows, opt.compression, fill), p, 0};
  }
  void link_time(const std::string& group) {
    for (const char* name : {"step", "time"}) {
      const std::string src = std::string(L::position) + "/" + name;
      const std::string dst = group + "/" + name;
      ctx.check(H5Lcreate_hard(file, src.c_str(), file, dst.c_str(), H5P_DEFAULT, H5P_DEFAULT), dst,
                "cannot create hard link");
    }
  }
  Series element(const std::string& group, hid_t type, const std::vector<std::uint64_t>& row_shape,
                 std::uint64_t chunk_rows) {
    h5::create_group(ctx, file, group);
    Series s = make(group + "/value", type, row_shape, chunk_rows);
    link_time(group);
    return s;
  }
  void append(Series& s, hid_t mem_type, const void* data, std::uint64_t rows) {
    h5::append_rows(ctx, s.dset, s.path, mem_type, data, rows, s.rows);
    s.rows += rows;
  }
  void layout_file(const RunDescription& run);
  void open_series();
  void start_swmr() {
    ctx.check(H5Fstart_swmr_write(file), "/", "cannot start SWMR writing (needs the HDF5 1.10 file format)");
  }
};

namespace {
// A write that failed (a full disk) can leave the superblock's end-of-allocation address beyond
// the file's end, and HDF5 then refuses the file as truncated. What lies below the last flush is
// intact, and the caller cuts the datasets back to it, so the missing tail may read as zeros:
// extend the file to that address (sparse). Superblock v2/v3 layout (HDF5 file format spec):
// signature (8), version, offset size, length size, flags, base address, extension address, then
// the end-of-file address at byte 28. Files of another layout are left to H5Fopen's verdict.
void extend_to_allocated_end(const h5::Ctx& c, const std::string& path) {
  const int fd = ::open(path.c_str(), O_RDWR | O_CLOEXEC);
  if (fd < 0) return;  // H5Fopen reports it
  unsigned char sb[48] = {};
  const bool read_all = ::pread(fd, sb, sizeof sb, 0) == static_cast<ssize_t>(sizeof sb);
  static constexpr unsigned char signature[8] = {0x89, 'H', 'D', 'F', '\r', '\n', 0x1a, '\n'};
  if (read_all && std::equal(signature, signature + 8, sb) && sb[8] >= 2 && sb[9] == 8) {
    std::uint64_t base = 0, eoa = 0;
    for (int i = 7; i >= 0; --i) {
      base = (base << 8) | sb[12 + i];
      eoa = (eoa << 8) | sb[28 + i];
    }
    const off_t size = ::lseek(fd, 0, SEEK_END);
    const std::uint64_t end = base + eoa;
    // A claim beyond 2^50 bytes is a corrupt superblock, not a torn tail: leave it to H5Fopen.
    if (size >= 0 && end > static_cast<std::uint64_t>(size) && end < (std::uint64_t{1} << 50)) {
      if (::ftruncate(fd, static_cast<off_t>(end)) != 0) {
        ::close(fd);
        c.fail("", "cannot extend the file to its allocated end of " + std::to_string(end) + " bytes");
      }
    }
  }
  ::close(fd);
}

void check_run(const h5::Ctx& c, const RunDescription& run) {
  const auto n = run.diameter.size();
  if (n < 1) c.fail(L::diameter, "no grains");
  if (run.mass.size() != n) c.fail(L::mass, "mass and diameter sizes differ");
  if (!(run.Lx > 0.0) || !(run.Ly > 0.0) || !std::isfinite(run.Lx) || !std::isfinite(run.Ly)) {
    c.fail(L::edges, "box edges must be positive and finite");
  }
}
}  // namespace

void TrajectoryWriter::Impl::layout_file(const RunDescription& run) {
  const auto N = static_cast<std::uint64_t>(n);
  // /h5md
  {
    Handle g = h5::create_group(ctx, file, "/h5md");
    h5::write_attr_ints(ctx, g, "version", {1, 1});
    Handle a = h5::create_group(ctx, file, "/h5md/author");
    h5::write_attr(ctx, a, "name", opt.author);
    Handle cr = h5::create_group(ctx, file, "/h5md/creator");
    h5::write_attr(ctx, cr, "name", std::string("grancorr"));
    h5::write_attr(ctx, cr, "version", std::string(version()) + " (" + source_revision() + ")");
    for (const char* m : {"/h5md/modules/lees_edwards", "/h5md/modules/contacts"}) {
      Handle mg = h5::create_group(ctx, file, m);
      h5::write_attr_ints(ctx, mg, "version", {1, 0});
    }
  }
  // /parameters
  {
    Handle g = h5::create_group(ctx, file, L::parameters);
    for (const auto& [k, v] : run.parameters) h5::write_attr(ctx, g, k, v);
    h5::write_attr(ctx, g, "grancorr_version", std::string(version()));
    h5::write_attr(ctx, g, "grancorr_revision", std::string(source_revision()));
  }
  // /particles/grains: time-independent diameter and mass
  h5::create_group(ctx, file, L::grains);
  h5::write_dataset(ctx, file, L::diameter, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, run.diameter.data(), {N});
  h5::write_dataset(ctx, file, L::mass, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, run.mass.data(), {N});
  {
    Handle b = h5::create_group(ctx, file, L::box);
    h5::write_attr(ctx, b, "dimension", std::int64_t{2});
    h5::write_attr_strings(ctx, b, "boundary", {"periodic", "periodic"});
  }
  // position owns step and time; everything else links to them.
  h5::create_group(ctx, file, L::position);
  step = make(std::string(L::position) + "/step", H5T_STD_I64LE, {}, 1024);
  time = make(std::string(L::position) + "/time", H5T_IEEE_F64LE, {}, 1024);
  position = make(std::string(L::position) + "/value", real_type(), {N, 2}, 1);
  edges = element(L::edges, H5T_IEEE_F64LE, {2, 2}, 256);
  {
    offset = element(L::le_offset, H5T_IEEE_F64LE, {}, 1024);
    Handle og = h5::open_group(ctx, file, L::le_offset);
    h5::write_attr(ctx, og, "direction", std::int64_t{0});
    h5::write_attr(ctx, og, "normal", std::int64_t{1});
  }
  if (wants(Element::velocity)) velocity = element(L::velocity, real_type(), {N, 2}, 1);
  if (wants(Element::force)) force = element(L::force, real_type(), {N, 2}, 1);
  if (wants(Element::angular_velocity) && opt.frictional)
    angular_velocity = element(L::angular_velocity, real_type(), {N}, 1);
  if (wants(Element::contacts)) {
    const std::uint64_t chunk = std::clamp<std::uint64_t>(N, 1024, 65536);
    h5::create_group(ctx, file, L::contacts);
    link_time(L::contacts);
    const std::string c = L::contacts;
    c_offset = make(c + "/offset", H5T_STD_I64LE, {}, 1024);
    c_pair = make(c + "/pair", H5T_STD_I32LE, {2}, chunk);
    c_normal = make(c + "/normal", real_type(), {2}, chunk);
    c_fn = make(c + "/force_normal", real_type(), {}, chunk);
    if (opt.frictional) c_ft = make(c + "/force_tangential", real_type(), {}, chunk);
    if (wants(Element::contact_velocities)) {
      c_vn = make(c + "/velocity_normal_pre", real_type(), {}, chunk);
      c_vt = make(c + "/velocity_tangential_pre", real_type(), {}, chunk);
    }
    const std::int64_t zero = 0;
    append(c_offset, H5T_NATIVE_INT64, &zero, 1);
  }
  if (wants(Element::observables)) {
    const std::string o = L::observables;
    h5::create_group(ctx, file, o);
    stress = element(o + "/stress", H5T_IEEE_F64LE, {2, 2}, 256);
    for (const char* name : scalar_observables) {
      const std::string sname(name);
      const bool integer = integer_observable(sname);
      scalars.push_back(element(o + "/" + sname, integer ? H5T_STD_I64LE : H5T_IEEE_F64LE, {}, 1024));
    }
  }
}

void TrajectoryWriter::Impl::open_series() {
  // Resume: reopen whatever the file has, with its current row counts.
  auto open = [&](const std::string& p) {
    Series s;
    if (!h5::exists(file, p)) return s;
    s.dset = h5::open_dataset(ctx, file, p);
    s.path = p;
    s.rows = h5::shape(ctx, s.dset, p).at(0);
    return s;
  };
  const std::string pos = L::position;
  step = open(pos + "/step");
  time = open(pos + "/time");
  position = open(pos + "/value");
  if (!position.dset.valid() || !step.dset.valid()) ctx.fail(L::position, "not a grancorr trajectory to resume");
  n = static_cast<std::int64_t>(h5::shape(ctx, position.dset, position.path).at(1));
  edges = open(std::string(L::edges) + "/value");
  if (!edges.dset.valid() || edges.rows == 0) ctx.fail(L::edges, "no box edges to resume from");
  double e0[4];
  h5::read_rows(ctx, edges.dset, edges.path, H5T_NATIVE_DOUBLE, e0, 0, 1);
  Lx = e0[0];
  Ly = e0[3];
  offset = open(std::string(L::le_offset) + "/value");
  velocity = open(std::string(L::velocity) + "/value");
  force = open(std::string(L::force) + "/value");
  angular_velocity = open(std::string(L::angular_velocity) + "/value");
  const std::string c = L::contacts;
  c_offset = open(c + "/offset");
  c_pair = open(c + "/pair");
  c_normal = open(c + "/normal");
  c_fn = open(c + "/force_normal");
  c_ft = open(c + "/force_tangential");
  c_vn = open(c + "/velocity_normal_pre");
  c_vt = open(c + "/velocity_tangential_pre");
  opt.frictional = angular_velocity.dset.valid() || c_ft.dset.valid();
  ElementMask m = 0;
  if (velocity.dset.valid()) m |= static_cast<unsigned>(Element::velocity);
  if (force.dset.valid()) m |= static_cast<unsigned>(Element::force);
  if (angular_velocity.dset.valid()) m |= static_cast<unsigned>(Element::angular_velocity);
  if (c_offset.dset.valid()) m |= static_cast<unsigned>(Element::contacts);
  if (c_vn.dset.valid()) m |= static_cast<unsigned>(Element::contact_velocities);
  stress = open(std::string(L::observables) + "/stress/value");
  if (stress.dset.valid()) {
    m |= static_cast<unsigned>(Element::observables);
    for (const char* name : scalar_observables) {
      scalars.push_back(open(std::string(L::observables) + "/" + name + "/value"));
      if (!scalars.back().dset.valid()) ctx.fail(std::string(L::observables) + "/" + name, "missing observable");
    }
  }
  opt.elements = m;
  // Floating-point precision follows the file.
  Handle t(H5Dget_type(position.dset));
  opt.single_precision = H5Tget_size(t) == 4;
}

TrajectoryWriter::TrajectoryWriter(const std::string& path, const RunDescription& run, const WriterOptions& options)
    : impl_(std::make_unique<Impl>()) {
  h5::silence_errors();
  auto& m = *impl_;
  m.ctx.file = path;
  m.path = path;
  m.opt = options;
  if (m.opt.compression < 0 || m.opt.compression > 9) m.ctx.fail("", "compression level must be 0–9");
  if (m.opt.flush_interval < 1) m.ctx.fail("", "flush interval must be >= 1");
  check_run(m.ctx, run);
  m.n = static_cast<std::int64_t>(run.diameter.size());
  m.Lx = run.Lx;
  m.Ly = run.Ly;
  Handle fapl(H5Pcreate(H5P_FILE_ACCESS));
  // SWMR needs the 1.10 file format.
  H5Pset_libver_bounds(fapl, H5F_LIBVER_V110, H5F_LIBVER_V110);
  m.file = Handle(m.ctx.check(H5Fcreate(path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, fapl), "", "cannot create file"));
  m.layout_file(run);
  m.ctx.check(H5Fflush(m.file, H5F_SCOPE_LOCAL), "", "cannot flush");
  m.start_swmr();
}

TrajectoryWriter::TrajectoryWriter(const std::string& path, const WriterOptions& options, std::int64_t keep_frames)
    : impl_(std::make_unique<Impl>()) {
  h5::silence_errors();
  auto& m = *impl_;
  m.ctx.file = path;
  m.path = path;
  m.opt = options;
  if (!std::filesystem::exists(path)) m.ctx.fail("", "no such file to resume");
  Handle fapl(H5Pcreate(H5P_FILE_ACCESS));
  H5Pset_libver_bounds(fapl, H5F_LIBVER_V110, H5F_LIBVER_V110);
  // A writer killed in SWMR mode leaves the superblock's open-for-write mark, and HDF5 1.10 then
  // refuses every open (even with H5F_ACC_SWMR_WRITE). The caller has made sure that no writer of
  // the file is alive (grancorr-sim holds OUTPUT.lock), so the mark is stale: clear it on open as
  // `h5clear -s` does, through the file-access property HDF5 registers for exactly that
  // ("clear_status_flags", H5F_ACS_CLEAR_STATUS_FLAGS_NAME, not in the public headers; there is no
  // public call that does it). The datasets are cut back to the caller's frame count below.
  extend_to_allocated_end(m.ctx, path);
  hbool_t clear = true;
  m.ctx.check(H5Pset(fapl, "clear_status_flags", &clear), "", "cannot ask HDF5 to clear a killed writer's mark");
  m.file = Handle(m.ctx.check(H5Fopen(path.c_str(), H5F_ACC_RDWR, fapl), "", "cannot open file to resume"));
  m.open_series();
  if (keep_frames < 0 || static_cast<std::uint64_t>(keep_frames) > m.step.rows) {
    m.ctx.fail(L::position,
               "cannot keep " + std::to_string(keep_frames) + " frames: the file has " + std::to_string(m.step.rows));
  }
  const auto keep = static_cast<std::uint64_t>(keep_frames);
  for (Series* s :
       {&m.step, &m.time, &m.position, &m.edges, &m.offset, &m.velocity, &m.force, &m.angular_velocity, &m.stress}) {
    if (s->dset.valid()) {
      if (s->rows < keep) m.ctx.fail(s->path, "fewer rows than the frames to keep");
      h5::set_rows(m.ctx, s->dset, s->path, keep);
      s->rows = keep;
    }
  }
  for (auto& s : m.scalars) {
    h5::set_rows(m.ctx, s.dset, s.path, keep);
    s.rows = keep;
  }
  if (m.c_offset.dset.valid()) {
    std::int64_t k = 0;
    h5::read_rows(m.ctx, m.c_offset.dset, m.c_offset.path, H5T_NATIVE_INT64, &k, keep, 1);
    h5::set_rows(m.ctx, m.c_offset.dset, m.c_offset.path, keep + 1);
    m.c_offset.rows = keep + 1;
    for (Series* s : {&m.c_pair, &m.c_normal, &m.c_fn, &m.c_ft, &m.c_vn, &m.c_vt}) {
      if (s->dset.valid()) {
        h5::set_rows(m.ctx, s->dset, s->path, static_cast<std::uint64_t>(k));
        s->rows = static_cast<std::uint64_t>(k);
      }
    }
    m.contacts = k;
  }
  m.frames = keep_frames;
  if (keep > 0) h5::read_rows(m.ctx, m.step.dset, m.step.path, H5T_NATIVE_INT64, &m.last_step, keep - 1, 1);
  m.ctx.check(H5Fflush(m.file, H5F_SCOPE_LOCAL), "", "cannot flush");
  m.start_swmr();
}

TrajectoryWriter::~TrajectoryWriter() {
  try {
    close();
  } catch (...) {  // NOLINT(bugprone-empty-catch): a destructor must not throw; close() reports errors
  }
}

void TrajectoryWriter::append(const FrameData& f) {
  auto& m = *impl_;
  if (m.closed) m.ctx.fail("", "append after close");
  const auto N = static_cast<std::size_t>(m.n);
  auto need = [&](const std::vector<double>& v, std::size_t size, const std::string& what) {
    if (v.size() != size) {
      m.ctx.fail(what, "frame " + std::to_string(m.frames) + " has " + std::to_string(v.size()) + " values, expected " +
                           std::to_string(size));
    }
  };
  if (m.frames > 0 && f.step <= m.last_step) {
    m.ctx.fail(m.step.path,
               "steps must increase (" + std::to_string(f.step) + " after " + std::to_string(m.last_step) + ")");
  }
  if (!std::isfinite(f.time)) m.ctx.fail(m.time.path, "non-finite time");
  need(f.position, 2 * N, m.position.path);
  const hid_t D = H5T_NATIVE_DOUBLE;
  // Data first, step last: a reader counts a frame only once its step is there.
  m.append(m.position, D, f.position.data(), 1);
  if (!(f.offset >= 0.0) || !(f.offset < m.Lx)) {
    m.ctx.fail(m.offset.path,
               "frame " + std::to_string(m.frames) + ": offset " + std::to_string(f.offset) + " outside [0, Lx)");
  }
  // edges rows (Lx, 0) and (Δ, Ly): the lattice vectors of the sheared box.
  const double edges[4] = {m.Lx, 0.0, f.offset, m.Ly};
  m.append(m.edges, D, edges, 1);
  if (m.velocity.dset.valid()) {
    need(f.velocity, 2 * N, m.velocity.path);
    m.append(m.velocity, D, f.velocity.data(), 1);
  }
  if (m.force.dset.valid()) {
    need(f.force, 2 * N, m.force.path);
    m.append(m.force, D, f.force.data(), 1);
  }
  if (m.angular_velocity.dset.valid()) {
    need(f.angular_velocity, N, m.angular_velocity.path);
    m.append(m.angular_velocity, D, f.angular_velocity.data(), 1);
  }
  if (m.c_offset.dset.valid()) {
    const std::size_t K = f.force_normal.size();
    if (f.pair.size() != 2 * K) m.ctx.fail(m.c_pair.path, "pair and force_normal sizes differ");
    need(f.normal, 2 * K, m.c_normal.path);
    m.append(m.c_pair, H5T_NATIVE_INT32, f.pair.data(), K);
    m.append(m.c_normal, D, f.normal.data(), K);
    m.append(m.c_fn, D, f.force_normal.data(), K);
    if (m.c_ft.dset.valid()) {
      need(f.force_tangential, K, m.c_ft.path);
      m.append(m.c_ft, D, f.force_tangential.data(), K);
    }
    if (m.c_vn.dset.valid()) {
      need(f.velocity_normal_pre, K, m.c_vn.path);
      need(f.velocity_tangential_pre, K, m.c_vt.path);
      m.append(m.c_vn, D, f.velocity_normal_pre.data(), K);
      m.append(m.c_vt, D, f.velocity_tangential_pre.data(), K);
    }
    m.contacts += static_cast<std::int64_t>(K);
    m.append(m.c_offset, H5T_NATIVE_INT64, &m.contacts, 1);
  }
  if (m.stress.dset.valid()) {
    m.append(m.stress, D, &f.stress[0][0], 1);
    for (std::size_t i = 0; i < m.scalars.size(); ++i) {
      const bool integer = H5Tget_class(Handle(H5Dget_type(m.scalars[i].dset))) == H5T_INTEGER;
      if (integer) {
        const auto v = static_cast<std::int64_t>(std::llround(f.scalars[i]));
        m.append(m.scalars[i], H5T_NATIVE_INT64, &v, 1);
      } else {
        m.append(m.scalars[i], D, &f.scalars[i], 1);
      }
    }
  }
  m.append(m.offset, D, &f.offset, 1);
  m.append(m.time, D, &f.time, 1);
  m.append(m.step, H5T_NATIVE_INT64, &f.step, 1);
  m.last_step = f.step;
  ++m.frames;
  if (++m.since_flush >= m.opt.flush_interval) flush();
}

void TrajectoryWriter::flush() {
  auto& m = *impl_;
  if (m.closed) return;
  m.ctx.check(H5Fflush(m.file, H5F_SCOPE_LOCAL), "", "cannot flush");
  m.since_flush = 0;
}

void TrajectoryWriter::close() {
  auto& m = *impl_;
  if (m.closed) return;
  m.closed = true;
  const herr_t flushed = H5Fflush(m.file, H5F_SCOPE_LOCAL);
  if (flushed < 0) {
    // The file cannot be written (e.g. a full disk). HDF5 1.10 cannot close such a file (the close
    // fails half-way and the library's exit handler crashes on it, SIGSEGV), so abandon it as a
    // killed writer would: its descriptor now points at /dev/null, the closes below succeed, and
    // the file keeps what was written before the fault.
    void* handle = nullptr;
    if (H5Fget_vfd_handle(m.file, H5P_DEFAULT, &handle) >= 0 && handle != nullptr) {
      const int null_fd = ::open("/dev/null", O_RDWR | O_CLOEXEC);
      if (null_fd >= 0) {
        ::dup2(null_fd, *static_cast<int*>(handle));
        ::close(null_fd);
      }
    }
  }
  m.ctx.check(flushed, "", "cannot flush");
  // Close every dataset before the file so the superblock's SWMR mark is cleared on close.
  for (Series* s : {&m.step, &m.time, &m.edges, &m.position, &m.offset, &m.velocity, &m.force, &m.angular_velocity,
                    &m.c_offset, &m.c_pair, &m.c_normal, &m.c_fn, &m.c_ft, &m.c_vn, &m.c_vt, &m.stress}) {
    s->dset.reset();
  }
  m.scalars.clear();
  m.file.reset();
}

std::int64_t TrajectoryWriter::frames() const noexcept { return impl_->frames; }
std::int64_t TrajectoryWriter::contacts_written() const noexcept { return impl_->contacts; }
const std::string& TrajectoryWriter::path() const noexcept { return impl_->path; }

void add_parameters(const std::string& path, const Parameters& parameters) {
  h5::silence_errors();
  h5::Ctx ctx{path};
  Handle file(ctx.check(H5Fopen(path.c_str(), H5F_ACC_RDWR, H5P_DEFAULT), "", "cannot open file"));
  Handle g(ctx.check(H5Gopen2(file, L::parameters, H5P_DEFAULT), L::parameters, "cannot open group"));
  for (const auto& [k, v] : parameters) {
    if (h5::has_attr(g, k)) ctx.check(H5Adelete(g, k.c_str()), L::parameters, "cannot replace attribute " + k);
    h5::write_attr(ctx, g, k, v);
  }
}

}  // namespace grancorr::formats
