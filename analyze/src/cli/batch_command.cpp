// grancorr-analyze batch RUNS...|--manifest FILE: the per-run analyses (corr, xi, aniso, forces, by
// the subcommands themselves) over many runs, one results file per run, skipped when up to date,
// in parallel (forked children, or MPI ranks under mpirun), and one table with the quantities
// derived across runs (ν_bc, ν_c). Usage, columns and rules: docs/analyses/batch.md.
#include <fcntl.h>
#include <sched.h>
#include <unistd.h>

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cctype>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <deque>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "batch_run.hpp"
#include "command_support.hpp"
#include "commands.hpp"
#include "grancorr/analyze/batch/batch_table.hpp"
#include "grancorr/formats/results_file.hpp"
#include "grancorr/formats/sweep_manifest.hpp"
#include "grancorr/formats/trajectory_reader.hpp"
#include "grancorr/support/child_process.hpp"
#include "grancorr/support/mpi_world.hpp"
#include "grancorr/support/output_probe.hpp"
#include "grancorr/support/progress_line.hpp"
#include "option_table.hpp"
#include "run_subcommand.hpp"

namespace grancorr::analyze {

namespace {

struct BatchOptions {
  std::vector<std::string> runs;
  std::string manifest;
  std::string analyses = "corr,xi,aniso,forces";
  std::string output = "batch.h5";
  std::string results_dir;
  std::string xi_el;
  int jobs = 0;
  std::string corr_args, xi_args, aniso_args, forces_args;
  bool json = false;
  bool quiet = false;
};

// What happened to one run.
struct Outcome {
  enum class Kind { pending, computed, skipped, failed } kind = Kind::pending;
  std::string error;
};

const char* kind_name(Outcome::Kind k) {
  switch (k) {
    case Outcome::Kind::computed:
      return "computed";
    case Outcome::Kind::skipped:
      return "skipped";
    case Outcome::Kind::failed:
      return "failed";
    case Outcome::Kind::pending:
      break;
  }
  return "pending";
}

Outcome::Kind kind_of(const std::string& s) {
  if (s == "computed") return Outcome::Kind::computed;
  if (s == "skipped") return Outcome::Kind::skipped;
  return Outcome::Kind::failed;
}

std::vector<std::string> parse_analyses(const std::string& list) {
  static const std::vector<std::string> known = {"corr", "xi", "aniso", "forces"};
  std::set<std::string> asked;
  std::size_t pos = 0;
  while (pos <= list.size()) {
    const std::size_t comma = std::min(list.find(',', pos), list.size());
    const std::string a = list.substr(pos, comma - pos);
    if (std::find(known.begin(), known.end(), a) == known.end())
      throw std::runtime_error("--analyses " + list + ": unknown analysis '" + a + "' (corr, xi, aniso, forces)");
    asked.insert(a);
    pos = comma + 1;
  }
  if (asked.count("xi") || asked.count("aniso")) asked.insert("corr");  // both read /corr
  std::vector<std::string> out;
  for (const auto& k : known)
    if (asked.count(k)) out.push_back(k);
  return out;
}

void check_xi_el(const std::string& x) {
  if (x.empty()) return;
  try {
    std::size_t pos = 0;
    const double v = std::stod(x, &pos);
    if (pos == x.size()) {
      if (!(v > 0) || !std::isfinite(v)) throw std::runtime_error("--xi-el " + x + ": must be a positive length");
      return;
    }
  } catch (const std::invalid_argument&) {
  } catch (const std::out_of_range&) {
  }
  if (!std::filesystem::exists(x)) throw std::runtime_error("--xi-el " + x + ": neither a number nor an existing file");
  const formats::ResultsReader r(x);
  if (!r.has(formats::ResultsGroup::corr) && !r.has(formats::ResultsGroup::xi))
    throw std::runtime_error("--xi-el " + x + ": neither /xi nor /corr: not a grancorr results file");
}

// A run of the batch, from the command line or a --manifest FILE: the sweep.json of
// `grancorr-sim sweep` (formats::SweepManifest) or text, one path per line, '#' starts a comment.
// Paths are relative to the file's directory unless absolute.
struct ManifestEntry {
  std::string path;
  std::string sweep_status;  // "done", "pending", "failed" from sweep.json; "" otherwise
  double nu = std::numeric_limits<double>::quiet_NaN(), e = std::numeric_limits<double>::quiet_NaN(),
         mu = std::numeric_limits<double>::quiet_NaN();
};

std::vector<ManifestEntry> read_manifest(const std::string& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw std::runtime_error("--manifest " + file + ": cannot open");
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string text = ss.str();
  // A binary file (e.g. a trajectory given by mistake) is refused before its bytes could reach a
  // message as "paths".
  if (const auto bad = std::find_if(text.begin(), text.end(),
                                    [](char c) { return c == '\0' || (c > 0 && c < 0x20 && !std::isspace(c)); });
      bad != text.end())
    throw std::runtime_error(
        fmt::format("--manifest {}: not a text file (a control byte at offset {}): give sweep.json "
                    "or a list of paths",
                    file, bad - text.begin()));
  const auto dir = std::filesystem::path(file).parent_path();
  auto resolve = [&](const std::string& p) {
    const std::filesystem::path q(p);
    return (q.is_absolute() ? q : dir / q).lexically_normal().string();
  };
  std::vector<ManifestEntry> out;
  const auto first = text.find_first_not_of(" \t\r\n");
  if (first != std::string::npos && text[first] == '{') {
    for (const auto& r : formats::sweep_manifest_from_json(text, "--manifest " + file).runs)
      out.push_back({resolve(r.path), formats::status_name(r.status), r.point.nu, r.point.e, r.point.mu});
    return out;
  }
  std::istringstream lines(text);
  std::string line;
  while (std::getline(lines, line)) {
    if (const auto hash = line.find('#'); hash != std::string::npos) line.resize(hash);
    const auto a = line.find_first_not_of(" \t\r"), b = line.find_last_not_of(" \t\r");
    if (a == std::string::npos) continue;
    out.push_back({resolve(line.substr(a, b - a + 1)), "", std::numeric_limits<double>::quiet_NaN(),
                   std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::quiet_NaN()});
  }
  return out;
}

// The runs of the command line, a directory standing for its *.h5 trajectories (sorted); the
// grancorr results files there (e.g. the *.results.h5 of an earlier batch) are skipped with a note.
std::vector<std::string> expand_run_directories(const std::vector<std::string>& runs, bool quiet) {
  namespace fs = std::filesystem;
  std::vector<std::string> out;
  for (const auto& r : runs) {
    std::error_code ec;
    if (!fs::is_directory(r, ec)) {
      out.push_back(r);
      continue;
    }
    std::vector<std::string> found;
    for (const auto& f : fs::directory_iterator(r, ec))
      if (f.path().extension() == ".h5" && f.is_regular_file(ec)) found.push_back(f.path().string());
    if (ec) throw std::runtime_error(r + ": cannot list the directory: " + ec.message());
    std::sort(found.begin(), found.end());
    std::size_t kept = 0;
    for (const auto& f : found) {
      bool trajectory = true;  // an unreadable file stays: its run fails with its own message
      try {
        trajectory = formats::ResultsReader(f).exists("/h5md");
      } catch (const std::exception&) {
      }
      if (!trajectory) {
        if (!quiet) std::fprintf(stderr, "batch: %s: skipped (a results file, not a trajectory)\n", f.c_str());
        continue;
      }
      out.push_back(f);
      ++kept;
    }
    if (kept == 0) throw std::runtime_error(r + ": a directory without trajectories (*.h5)");
  }
  return out;
}

std::string results_path(const std::string& run, const std::string& dir) {
  namespace fs = std::filesystem;
  const fs::path p(run);
  std::string stem = p.filename().string();
  if (stem.size() > 3 && stem.ends_with(".h5")) stem.resize(stem.size() - 3);
  const fs::path d = dir.empty() ? p.parent_path() : fs::path(dir);
  return (d / (stem + ".results.h5")).string();
}

std::string duration(double s) {
  if (!std::isfinite(s) || s < 0) return "?";
  const auto t = static_cast<long>(std::lround(s));
  return t >= 3600 ? fmt::format("{}h{:02}m", t / 3600, t / 60 % 60) : fmt::format("{}m{:02}s", t / 60, t % 60);
}

// The progress line's text: runs done/total, the run last started or ended, ETA.
std::string progress_text(std::size_t done, std::size_t total, std::size_t failed, double elapsed,
                          const std::string& current) {
  const double eta = done ? elapsed / static_cast<double>(done) * static_cast<double>(total - done)
                          : std::numeric_limits<double>::quiet_NaN();
  return fmt::format("batch: {}/{} runs done ({} failed), ETA {}, now: {}", done, total, failed, duration(eta),
                     current);
}

Outcome run_in_process(const BatchRunSpec& spec) {
  try {
    return {process_run(spec) == RunOutcome::skipped ? Outcome::Kind::skipped : Outcome::Kind::computed, ""};
  } catch (const std::exception& e) {
    const std::string what = e.what();  // most messages already start with the file's name
    return {Outcome::Kind::failed, what.rfind(spec.run, 0) == 0 ? what : spec.run + ": " + what};
  }
}

// Up to `jobs` runs at a time, each in a forked child (HDF5 here is not thread-safe; a child also
// isolates a crash on a corrupt file). A child reports "KIND\tmessage" through a pipe.
void run_forked(const std::vector<BatchRunSpec>& specs, const std::vector<std::size_t>& todo, int jobs,
                std::vector<Outcome>& out, support::ProgressLine& progress, std::size_t& done, std::size_t& failed) {
  const auto start = std::chrono::steady_clock::now();
  auto show = [&](const std::string& current) {
    if (progress.due())
      progress.show(progress_text(done, specs.size(), failed,
                                  std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(),
                                  current));
  };
  support::ChildLoop loop;
  loop.jobs = jobs;
  loop.start = [&](std::size_t i) {
    support::ChildSetup setup;
    // A child ends with the batch (e.g. killed): no orphan keeps writing while a rerun redoes its run.
    setup.death_signal = SIGKILL;
    setup.result_pipe = true;
    support::Child child = support::start_forked(
        [&](int fd) {
          const Outcome o = run_in_process(specs[i]);
          std::string msg = std::string(kind_name(o.kind)) + "\t" + o.error.substr(0, 3500);
          for (char& c : msg)
            if (c == '\n') c = ' ';
          const ssize_t w = ::write(fd, msg.data(), msg.size());
          return w == static_cast<ssize_t>(msg.size()) ? 0 : 3;
        },
        setup);
    show(specs[i].run);
    return child;
  };
  loop.ended = [&](std::size_t i, const support::ChildExit& exit, support::Child& child) {
    const std::string msg = child.read_result();
    Outcome& o = out[i];
    if (exit.signal != 0) {
      o = {Outcome::Kind::failed, fmt::format("{}: the analysis crashed (signal {}: {})", specs[i].run, exit.signal,
                                              ::strsignal(exit.signal))};
    } else if (const auto tab = msg.find('\t'); tab == std::string::npos || exit.code != 0) {
      o = {Outcome::Kind::failed, specs[i].run + ": the analysis process ended without a result"};
    } else {
      o = {kind_of(msg.substr(0, tab)), msg.substr(tab + 1)};
    }
    ++done;
    if (o.kind == Outcome::Kind::failed) ++failed;
    show(specs[i].run);
  };
  support::run_children(std::deque<std::size_t>(todo.begin(), todo.end()), loop);
}

// Under mpirun: rank r takes runs r, r + R, r + 2R, ... (deterministic), in-process (no fork under
// MPI); rank 0 gathers the outcomes.
void run_mpi(const support::MpiWorld& mpi, const std::vector<BatchRunSpec>& specs, const std::vector<std::size_t>& todo,
             std::vector<Outcome>& out) {
  std::vector<std::string> mine;
  for (std::size_t k = static_cast<std::size_t>(mpi.rank()); k < todo.size();
       k += static_cast<std::size_t>(mpi.size())) {
    const Outcome o = run_in_process(specs[todo[k]]);
    mine.push_back(fmt::format("{}\t{}\t{}", todo[k], kind_name(o.kind), o.error));
  }
  const auto all = mpi.gather(mine);
  mpi.barrier();
  for (const auto& s : all) {
    const auto a = s.find('\t'), b = s.find('\t', a + 1);
    out.at(std::stoul(s.substr(0, a))) = {kind_of(s.substr(a + 1, b - a - 1)), s.substr(b + 1)};
  }
}

const OptionTable<BatchOptions>& batch_table() {
  using O = BatchOptions;
  static const OptionTable<O> table{
      {"runs", &O::runs, "Trajectory files (H5MD, grancorr layout)"},
      {"--manifest", &O::manifest,
       "The runs from a file: sweep.json of `grancorr-sim sweep` (paths relative to it), or text, one path per line, "
       "# comments"},
      {"--analyses", &O::analyses, "Comma-separated subset of corr,xi,aniso,forces (xi and aniso imply corr)",
       parsed_by([](const std::string& s) { (void)parse_analyses(s); }),
       [](const std::string& s) { return parse_analyses(s); }},  // recorded as the analyses run
      {"-o,--output", &O::output, "Table TABLE.h5; TABLE.csv and TABLE.json are written beside it"},
      {"--results-dir", &O::results_dir,
       "Directory of the per-run results files <run-stem>.results.h5 (default: beside each run)"},
      {"--xi-el", &O::xi_el,
       "Elastic reference length for xi/xi_el, as `xi --xi-el`: a length (the run's length unit), or the results file "
       "of a dilute reference run (default: 1.013 x the run's mean diameter, flagged in the table)",
       positive_or_path()},
      {"-j,--jobs", &O::jobs,
       "Runs at once, each in a child process with --threads 1 when > 1 (default: the cores this process may use); "
       "ignored under mpirun (one run at a time per rank)",
       in_range(1, 4096)},
      {"--corr-args", &O::corr_args, "Extra options of the corr step, e.g. \"--method fft --dl 0.05\""},
      {"--xi-args", &O::xi_args, "Extra options of the xi step, e.g. \"--bootstrap 200\""},
      {"--aniso-args", &O::aniso_args, "Extra options of the aniso step"},
      {"--forces-args", &O::forces_args, "Extra options of the forces step, e.g. \"--frames 10::\""},
      {"--json", &O::json, "Print the table as JSON on stdout instead of the summary"},
      {"-q,--quiet", &O::quiet, "No progress line on stderr"},
  };
  return table;
}

void run_batch(BatchOptions o, CommandContext& ctx) {
  const support::MpiWorld* mpi = ctx.mpi && ctx.mpi->parallel() ? ctx.mpi : nullptr;
  // --- Everything checked before any work: a bad option writes nothing (exit 2).
  if (!o.runs.empty() && !o.manifest.empty()) throw std::runtime_error("give runs or --manifest, not both");
  std::vector<ManifestEntry> entries;
  if (!o.manifest.empty())
    entries = read_manifest(o.manifest);
  else
    for (const auto& r : expand_run_directories(o.runs, o.quiet || o.json))
      entries.push_back(ManifestEntry{r, "", std::numeric_limits<double>::quiet_NaN(),
                                      std::numeric_limits<double>::quiet_NaN(),
                                      std::numeric_limits<double>::quiet_NaN()});
  // DIR/*.h5 also globs a previous batch's results files: they are not runs (skipped with a note).
  std::erase_if(entries, [&](const ManifestEntry& e) {
    if (!formats::is_results_file(e.path)) return false;
    if (!mpi || mpi->rank() == 0)
      std::fprintf(stderr, "batch: %s: a results file, not a trajectory (skipped)\n", e.path.c_str());
    return true;
  });
  if (entries.empty())
    throw std::runtime_error(o.manifest.empty() ? "no runs given" : "--manifest " + o.manifest + ": no runs");
  const auto analyses = parse_analyses(o.analyses);  // the options are checked as parsed (batch_table)
  // The cores this process may use (e.g. a batch allocation), not all of the node's.
  cpu_set_t cpus;
  CPU_ZERO(&cpus);
  const int cores = ::sched_getaffinity(0, sizeof cpus, &cpus) == 0
                        ? std::max(1, CPU_COUNT(&cpus))
                        : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  const int jobs = o.jobs > 0 ? o.jobs : cores;
  check_xi_el(o.xi_el);
  const TablePaths table = table_paths(o.output);
  {
    const auto parent = std::filesystem::path(table.h5).parent_path();
    if (!parent.empty() && !std::filesystem::is_directory(parent))
      throw std::runtime_error("-o " + o.output + ": the directory " + parent.string() + " does not exist");
    for (const auto& f : {table.h5, table.csv, table.json})
      if (const auto why = support::cannot_write(f); !why.empty())
        throw std::runtime_error("-o " + o.output + ": cannot write " + f + ": " + why);
  }
  // Several runs at once: one thread each; a single run at a time (-j 1, or one run) keeps corr's default.
  const bool children_single_threaded =
      mpi ? false : std::min<std::size_t>(static_cast<std::size_t>(jobs), entries.size()) > 1;
  const int threads = mpi ? std::max(1, cores / std::max(1, mpi->node_size())) : (children_single_threaded ? 1 : 0);
  std::vector<BatchRunSpec> specs;
  std::map<std::string, std::string> result_owner;
  for (const auto& e : entries) {
    BatchRunSpec s;
    s.run = e.path;
    s.results = results_path(e.path, o.results_dir);
    s.analyses = analyses;
    s.corr_args = o.corr_args;
    s.xi_args = o.xi_args;
    s.aniso_args = o.aniso_args;
    s.forces_args = o.forces_args;
    s.xi_el = o.xi_el;
    s.threads = threads;
    s.command_line = ctx.command_line;
    const auto [it, fresh] = result_owner.emplace(s.results, s.run);
    if (!fresh)
      throw std::runtime_error("runs " + it->second + " and " + s.run + " would share the results file " + s.results +
                               " (use distinct file names, or list a run once)");
    specs.push_back(s);
  }
  check_batch_steps(specs.front());  // the same options for every run
  // The results files can be written (as RESULTS.part, renamed at the end): found out now, not
  // after the analyses. A --results-dir made here is removed again when they cannot.
  bool made_results_dir = false;
  if (!o.results_dir.empty() && !std::filesystem::is_directory(o.results_dir)) {
    std::error_code ec;
    made_results_dir = std::filesystem::create_directories(o.results_dir, ec);
    if (ec || !std::filesystem::is_directory(o.results_dir))
      throw std::runtime_error("--results-dir " + o.results_dir + ": cannot create the directory");
  }
  for (const auto& s : specs)  // a missing run fails on its own and writes nothing
    if (const auto why = std::filesystem::exists(s.run) ? support::cannot_write(s.results + ".part") : "";
        !why.empty()) {
      if (made_results_dir) std::filesystem::remove(o.results_dir);
      throw std::runtime_error(s.run + ": cannot write its results file " + s.results + ": " + why);
    }

  // --- The runs.
  std::vector<Outcome> outcomes(specs.size());
  std::vector<std::size_t> todo;
  for (std::size_t i = 0; i < specs.size(); ++i) {
    const auto& st = entries[i].sweep_status;
    if (!st.empty() && st != "done")
      outcomes[i] = {Outcome::Kind::failed, specs[i].run + ": the sweep lists this run as " + st + ", not done"};
    else
      todo.push_back(i);
  }
  const bool root = !mpi || mpi->rank() == 0;
  if (mpi) {
    run_mpi(*mpi, specs, todo, outcomes);
  } else {
    support::ProgressLine progress(!o.quiet, std::chrono::milliseconds(0));  // every start and end
    std::size_t done = specs.size() - todo.size(), failed = done;
    run_forked(specs, todo, std::max(1, std::min<int>(jobs, static_cast<int>(todo.size()))), outcomes, progress, done,
               failed);
    progress.erase();
  }

  // --- The table, by rank 0 alone, from the results files.
  int code = 0;
  std::string table_error;
  if (root) {
    try {
      std::vector<BatchRow> rows(specs.size());
      std::size_t computed = 0, skipped = 0, failed = 0;
      for (std::size_t i = 0; i < specs.size(); ++i) {
        BatchRow& row = rows[i];
        row.path = specs[i].run;
        Outcome oc = outcomes[i];
        if (oc.kind != Outcome::Kind::failed) {
          try {
            read_run_parameters(specs[i].run, row);
            read_run_results(specs[i].results, analyses, row);
          } catch (const std::exception& e) {
            oc = {Outcome::Kind::failed, specs[i].run + ": reading back the results: " + e.what()};
          }
        }
        if (oc.kind == Outcome::Kind::failed) {
          row = BatchRow{};
          row.path = specs[i].run;
          try {
            read_run_parameters(specs[i].run, row);  // what can still be said about it
          } catch (const std::exception&) {
            row.values = BatchRow{}.values;
          }
          if (std::isnan(row.get("nu"))) row.set("nu", entries[i].nu);
          if (std::isnan(row.get("e"))) row.set("e", entries[i].e);
          if (std::isnan(row.get("mu"))) row.set("mu", entries[i].mu);
          row.status = "failed";
          row.error = oc.error;
          ++failed;
        } else {
          row.status = "ok";
          (oc.kind == Outcome::Kind::skipped ? skipped : computed)++;
        }
      }
      const BatchDerived derived = derive_across_runs(rows);
      std::vector<std::string> inputs;
      for (const auto& s : specs)
        if (std::filesystem::exists(s.run)) inputs.push_back(s.run);
      if (!o.manifest.empty()) inputs.push_back(o.manifest);
      const formats::Provenance p = make_provenance("batch", ctx.command_line, batch_table().provenance(o), inputs);
      const std::string xi_el_source = o.xi_el.empty()
                                           ? fmt::format(
                                                 "default: {} x the run's mean diameter (binary-collision estimate for "
                                                 "Delta = 0.26 sigma, docs/references.md#the-seed-paper; pass --xi-el "
                                                 "for another size distribution)",
                                                 default_xi_el_over_sigma)
                                           : "--xi-el " + o.xi_el;
      write_batch_table(table, rows, derived, p,
                        {{"xi_el_source", xi_el_source},
                         {"nu_bc_method",
                          "first upward crossing of xi/xi_el = 1.25 along nu of the linear interpolant "
                          "(per e, mu); error propagated from the two bracketing points"},
                         {"nu_c_method",
                          "weighted fit xi = A (nu_c - nu)^-alpha (GSL multifit_nlinear) over the network points "
                          "(xi/xi_el >= 1.25), >= 4 of them; errors from the covariance, not rescaled "
                          "(chi2_dof reported); NaN with a note when nu_c - max nu <= 2x its error or "
                          "alpha < 2 sigma"}});
      code = failed > 0 ? 1 : 0;
      if (o.json) {
        std::FILE* f = std::fopen(table.json.c_str(), "rb");
        if (f) {
          char buf[65536];
          std::size_t n = 0;
          while ((n = std::fread(buf, 1, sizeof buf, f)) > 0) std::fwrite(buf, 1, n, stdout);
          std::fclose(f);
        }
      } else {
        std::printf("batch: %zu runs: %zu computed, %zu up to date (skipped), %zu failed\n", specs.size(), computed,
                    skipped, failed);
        for (const auto& r : rows)
          if (r.status == "failed") std::printf("  failed: %s\n", r.error.c_str());
        for (const auto& t : derived.nu_bc)
          std::printf("  e = %g, mu = %g: nu_bc = %s (%zu points)\n", t.e, t.mu,
                      std::isfinite(t.nu_bc) ? fmt::format("{:.4f} ± {:.4f}", t.nu_bc, t.nu_bc_err).c_str() : "none",
                      t.points);
        for (const auto& d : derived.nu_c)
          std::printf(
              "  e = %g, mu = %g: nu_c = %s\n", d.e, d.mu,
              std::isfinite(d.nu_c)
                  ? fmt::format("{:.4f} ± {:.4f}, alpha = {:.3f} ± {:.3f}, chi2/dof = {:.3g} ({} network points)",
                                d.nu_c, d.nu_c_err, d.alpha, d.alpha_err, d.chi2_dof, d.points)
                        .c_str()
                  : ("none (" + d.note + ")").c_str());
        std::printf("table: %s, %s, %s\n", table.h5.c_str(), table.csv.c_str(), table.json.c_str());
      }
    } catch (const std::exception& e) {
      table_error = e.what();
      code = 2;
    }
  }
  if (mpi) code = mpi->all_max(code);  // every rank ends with rank 0's code
  if (!table_error.empty()) throw std::runtime_error(table_error);
  if (code == 2) throw std::runtime_error("the table was not written (see rank 0)");
  ctx.exit_code = code;
}

}  // namespace

void add_batch_command(CLI::App& app, CommandContext& ctx) {
  add_table_command(
      app, ctx, "batch",
      "The per-run analyses over many runs: for each run the subcommands corr, xi, aniso, forces exactly as\n"
      "a user calls them, into DIR/<run-stem>.results.h5 (skipped when up to date), then one table (HDF5, CSV,\n"
      "JSON) with a row per run and nu_bc, nu_c per (e, mu). Parallel: -j children, or the ranks of mpirun.\n"
      "Exit code 0: all runs ok; 1: some failed (their rows say why); 2: bad options, nothing done.\n"
      "See docs/analyses/batch.md.",
      batch_table(), run_batch);
}

}  // namespace grancorr::analyze
