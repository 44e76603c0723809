// bench_import: speed of grancorr-analyze import on a generated large LAMMPS dump (issue 21: the
// target is parsing at >= 200 MB/s of dump text per core) and its peak memory (O(one frame)).
// Writes a dump custom of N atoms x F frames (the columns of data-samples/lammps, 12 significant
// digits) and optionally a dump local of 2N pairs, then times (1) the dump reader alone
// (std::from_chars into columns) and (2) the whole import into an H5MD trajectory. Prints a table;
// peak RSS from getrusage after each pass (the process's high-water mark).
#include <sys/resource.h>

#include <CLI/CLI.hpp>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <random>
#include <string>
#include <vector>

#include "grancorr/analyze/import/dump_import.hpp"
#include "grancorr/analyze/import/dump_reader.hpp"

namespace imp = grancorr::analyze::import;
namespace fs = std::filesystem;

namespace {
// CPU seconds of this process (user + system): on a shared machine the wall time measures the
// other processes too.
double cpu_seconds() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return static_cast<double>(u.ru_utime.tv_sec + u.ru_stime.tv_sec) +
         1e-6 * static_cast<double>(u.ru_utime.tv_usec + u.ru_stime.tv_usec);
}
double peak_mib() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return static_cast<double>(u.ru_maxrss) / 1024.0;
}

void write_dumps(const std::string& atoms, const std::string& pairs, int n, int frames) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const double L = std::sqrt(n * 0.785 / 0.8), rate = 1.0, dt = 1e-4;
  std::FILE* fa = std::fopen(atoms.c_str(), "w");
  std::FILE* fp = pairs.empty() ? nullptr : std::fopen(pairs.c_str(), "w");
  std::vector<double> x(n), y(n), dia(n);
  for (int a = 0; a < n; ++a) {
    x[a] = L * u(rng);
    y[a] = L * u(rng);
    dia[a] = 0.9 + 0.2 * u(rng);
  }
  for (int f = 0; f < frames; ++f) {
    const long step = 1000L * f;
    double xy = std::fmod(rate * L * dt * static_cast<double>(step), L);
    if (xy > 0.5 * L) xy -= L;
    auto box = [&](std::FILE* out) {
      std::fprintf(out, "ITEM: BOX BOUNDS xy xz yz pp pp pp\n%.16e %.16e %.16e\n0 %.16e 0\n-0.5 0.5 0\n",
                   std::min(0.0, xy), L + std::max(0.0, xy), xy, L);
    };
    std::fprintf(fa, "ITEM: TIMESTEP\n%ld\nITEM: NUMBER OF ATOMS\n%d\n", step, n);
    box(fa);
    std::fprintf(fa, "ITEM: ATOMS id type diameter mass x y vx vy fx fy omegaz\n");
    for (int a = 0; a < n; ++a) {
      const double d = dia[a];
      std::fprintf(fa, "%d 1 %.12g %.12g %.12g %.12g %.12g %.12g %.12g %.12g 0\n", a + 1, d, 0.785 * d * d,
                   x[a] + 0.01 * u(rng), y[a], u(rng) - 0.5, u(rng) - 0.5, 100 * u(rng) - 50, 100 * u(rng) - 50);
    }
    if (fp) {
      std::fprintf(fp, "ITEM: TIMESTEP\n%ld\nITEM: NUMBER OF ENTRIES\n%d\n", step, 2 * n);
      box(fp);
      std::fprintf(fp, "ITEM: ENTRIES c_p[1] c_p[2] c_f[1] c_f[2] c_f[3]\n");
      for (int k = 0; k < 2 * n; ++k) {
        const int i = 1 + k / 2, j = 1 + (k / 2 + 1 + k % 2) % n;
        std::fprintf(fp, "%d %d %.12g %.12g %.12g\n", i, j, 1.0 + 0.1 * u(rng), 30 * u(rng) - 15, 30 * u(rng) - 15);
      }
    }
  }
  std::fclose(fa);
  if (fp) std::fclose(fp);
}
}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"bench_import: MB/s of LAMMPS dump text parsed and imported, and peak memory"};
  int n = 200000, frames = 5;
  bool with_pairs = true;
  std::string dir = fs::temp_directory_path().string();
  app.add_option("-N,--atoms", n, "atoms per frame")->capture_default_str()->check(CLI::Range(10, 50000000));
  app.add_option("--frames", frames, "frames")->capture_default_str()->check(CLI::Range(2, 100000));
  app.add_flag("!--no-pairs", with_pairs, "no dump local (atoms only)");
  app.add_option("--dir", dir, "where the generated dumps and trajectory go")->capture_default_str();
  CLI11_PARSE(app, argc, argv);
  std::setvbuf(stdout, nullptr, _IOLBF, 0);
  const std::string atoms = dir + "/bench_import_atoms.dump",
                    pairs = with_pairs ? dir + "/bench_import_pairs.dump" : "";
  const std::string out = dir + "/bench_import.h5";
  write_dumps(atoms, pairs, n, frames);
  const double mb = static_cast<double>(fs::file_size(atoms) + (with_pairs ? fs::file_size(pairs) : 0)) / 1e6;
  std::printf("dump text: %.1f MB (%d atoms x %d frames%s); peak RSS after writing %.1f MiB\n", mb, n, frames,
              with_pairs ? ", + 2N pairs per frame" : "", peak_mib());
  // (1) the reader alone
  auto t0 = std::chrono::steady_clock::now();
  double c0 = cpu_seconds();
  std::uint64_t bytes = 0;
  for (const std::string& p : {atoms, pairs}) {
    if (p.empty()) continue;
    imp::DumpStream s(p, "--atoms");
    imp::DumpHeader h;
    std::vector<std::vector<double>> v;
    while (s.next_header(h)) {
      std::vector<int> all;
      std::vector<std::string> names;
      for (std::size_t c = 0; c < h.columns.size(); ++c) {
        all.push_back(static_cast<int>(c));
        names.push_back(h.columns[c]);
      }
      s.read_rows(all, names, v);
    }
    bytes += s.bytes();
  }
  double sec = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  double cpu = cpu_seconds() - c0;
  std::printf("%-34s wall %6.2f s %7.1f MB/s   CPU %6.2f s %7.1f MB/CPU-s   peak RSS %7.1f MiB\n",
              "parse (every column)", sec, static_cast<double>(bytes) / 1e6 / sec, cpu,
              static_cast<double>(bytes) / 1e6 / cpu, peak_mib());
  // (2) the whole import
  imp::ImportOptions o;
  o.atoms = atoms;
  o.pairs = pairs;
  o.shear_rate = 1.0;
  o.time_step = 1e-4;
  o.output = out;
  t0 = std::chrono::steady_clock::now();
  c0 = cpu_seconds();
  const auto rep = imp::import_dump(o);
  sec = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  cpu = cpu_seconds() - c0;
  std::printf(
      "%-34s wall %6.2f s %7.1f MB/s   CPU %6.2f s %7.1f MB/CPU-s   peak RSS %7.1f MiB (%lld frames, %lld contacts)\n",
      "import (parse + convert + H5MD)", sec, static_cast<double>(rep.text_bytes) / 1e6 / sec, cpu,
      static_cast<double>(rep.text_bytes) / 1e6 / cpu, peak_mib(), static_cast<long long>(rep.frames),
      static_cast<long long>(rep.contacts));
  std::printf("one frame in memory: %.1f MiB of parsed columns (atoms), trajectory %.1f MB\n",
              static_cast<double>(n) * 11 * 8 / 1048576.0, static_cast<double>(fs::file_size(out)) / 1e6);
  fs::remove(atoms);
  if (!pairs.empty()) fs::remove(pairs);
  fs::remove(out);
  return 0;
}
