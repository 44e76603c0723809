#include "fuzz_entry.hpp"

#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>

#include "grancorr/formats/error.hpp"
#include "grancorr/formats/trajectory_reader.hpp"

namespace grancorr::fuzz {

namespace {

// HDF5 opens files by name only (the core driver's file images bypass the reader's own open
// path, which is what is under test), so the bytes go to a per-process file.
std::string scratch_path() {
  const char* dir = std::getenv("TMPDIR");
  return std::string(dir && *dir ? dir : "/tmp") + "/grancorr-fuzz-" + std::to_string(::getpid()) + ".h5";
}

bool write_file(const std::string& path, const std::uint8_t* data, std::size_t size) {
  FILE* f = std::fopen(path.c_str(), "wb");
  if (!f) return false;
  const bool ok = std::fwrite(data, 1, size, f) == size;
  return std::fclose(f) == 0 && ok;
}

void read_everything(const formats::TrajectoryReader& r) {
  (void)r.author();
  (void)r.creator();
  (void)r.elements();
  for (const auto& [name, value] : r.parameters()) (void)r.parameter(name);
  // A few frames are enough to reach every reading path; more only slows the fuzzer.
  const std::int64_t frames = std::min<std::int64_t>(r.frames(), 8);
  for (std::int64_t t = 0; t < frames; ++t) {
    (void)r.box(t);
    (void)r.position(t);
    if (r.has(formats::Element::velocity)) (void)r.velocity(t);
    if (r.has(formats::Element::force)) (void)r.force(t);
    if (r.has(formats::Element::angular_velocity)) (void)r.angular_velocity(t);
    if (r.has(formats::Element::contacts)) {
      (void)r.contact_count(t);
      (void)r.contacts(t, r.has(formats::Element::contact_velocities));
    }
  }
  if (frames > 0) (void)r.positions(0, frames);
  for (const char* name : formats::scalar_observables) {
    if (r.has_observable(name)) (void)r.observable(name, 0, frames);
  }
  if (r.has_observable("stress")) (void)r.stress(0, frames);
}

}  // namespace

int read_trajectory_bytes(const std::uint8_t* data, std::size_t size) {
  static const std::string path = scratch_path();
  if (!write_file(path, data, size)) std::abort();  // the harness itself is broken: stop loudly
  try {
    const formats::TrajectoryReader r(path);
    read_everything(r);
  } catch (const formats::FormatError&) {
    // The reader's answer to a bad file.
  }
  std::error_code ec;
  std::filesystem::remove(path, ec);
  return 0;
}

}  // namespace grancorr::fuzz
