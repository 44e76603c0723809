#include "grancorr/support/mpi_world.hpp"

#include <algorithm>
#include <cerrno>  // program_invocation_short_name (glibc)
#include <cstdlib>
#include <limits>
#include <initializer_list>
#include <stdexcept>
#include <string>

#if GRANCORR_HAVE_MPI
// The C API only: without these, mpi.h pulls in the deprecated C++ bindings (and their library).
#define OMPI_SKIP_MPICXX 1
#define MPICH_SKIP_MPICXX 1
#include <mpi.h>
#endif

namespace grancorr::support {

namespace {
// The first of the variables that is set, as an int (fallback when none is).
int first_env_int(std::initializer_list<const char*> names, int fallback, bool& found) {
  for (const char* name : names) {
    if (const char* v = std::getenv(name); v && *v) {
      found = true;
      return std::atoi(v);
    }
  }
  return fallback;
}

#if GRANCORR_HAVE_MPI
void check(int rc, const char* what) {
  if (rc != MPI_SUCCESS) throw std::runtime_error(std::string("MPI: ") + what + " failed");
}

int count_of(std::size_t n) {
  if (n > static_cast<std::size_t>(std::numeric_limits<int>::max())) {
    throw std::length_error("MPI: message of " + std::to_string(n) + " values exceeds the int count of MPI");
  }
  return static_cast<int>(n);
}

// Where each rank's part lands in a gather at rank 0 (counts and offsets meaningful at rank 0 only).
struct GatherLayout {
  std::vector<int> counts, displs;
  std::size_t total = 0;
};

GatherLayout gather_layout(int n, int rank, int size) {
  GatherLayout g;
  g.counts.resize(rank == 0 ? static_cast<std::size_t>(size) : 0);
  check(MPI_Gather(&n, 1, MPI_INT, g.counts.data(), 1, MPI_INT, 0, MPI_COMM_WORLD), "MPI_Gather");
  g.displs.resize(g.counts.size());
  for (std::size_t r = 0; r < g.counts.size(); ++r) {
    g.displs[r] = count_of(g.total);
    g.total += static_cast<std::size_t>(g.counts[r]);
  }
  count_of(g.total);  // the last offset must fit an int too
  return g;
}
#endif
}  // namespace

LaunchInfo launch_info() {
  // OpenMPI's mpirun sets OMPI_COMM_WORLD_*, PMIx launchers PMIX_RANK, Slurm's PMI(2) PMI_*.
  LaunchInfo l;
  bool found = false;
  l.rank = first_env_int({"OMPI_COMM_WORLD_RANK", "PMIX_RANK", "PMI_RANK"}, 0, found);
  l.size = first_env_int({"OMPI_COMM_WORLD_SIZE", "PMIX_SIZE", "PMI_SIZE"}, 1, found);
  l.under_mpirun = found;
  return l;
}

bool MpiWorld::built_with_mpi() noexcept {
#if GRANCORR_HAVE_MPI
  return true;
#else
  return false;
#endif
}

MpiWorld::MpiWorld([[maybe_unused]] int* argc, [[maybe_unused]] char*** argv) {
  const LaunchInfo launch = launch_info();
#if GRANCORR_HAVE_MPI
  // Only under a launcher: a singleton MPI_Init would start a runtime for nothing (or fail offline).
  if (!launch.under_mpirun) return;
  int provided = 0;
  check(MPI_Init_thread(argc, argv, MPI_THREAD_FUNNELED, &provided), "MPI_Init_thread");
  initialised_ = true;
  MPI_Comm_rank(MPI_COMM_WORLD, &rank_);
  MPI_Comm_size(MPI_COMM_WORLD, &size_);
  MPI_Comm node;
  MPI_Comm_split_type(MPI_COMM_WORLD, MPI_COMM_TYPE_SHARED, 0, MPI_INFO_NULL, &node);
  MPI_Comm_size(node, &node_size_);
  MPI_Comm_free(&node);
#else
  // Started by mpirun as several processes, a build without MPI would run everything once per
  // process (and write the same outputs concurrently): refuse instead.
  if (launch.size > 1) {
    throw std::runtime_error("launched by mpirun as " + std::to_string(launch.size) + " processes, but this " +
                             program_invocation_short_name +
                             " was built without MPI (GRANCORR_WITH_MPI=OFF or OpenMPI not found): run it without "
                             "mpirun, or rebuild with MPI");
  }
#endif
}

MpiWorld::~MpiWorld() {
#if GRANCORR_HAVE_MPI
  if (initialised_) MPI_Finalize();
#endif
}

void MpiWorld::barrier() const {
#if GRANCORR_HAVE_MPI
  if (initialised_) check(MPI_Barrier(MPI_COMM_WORLD), "MPI_Barrier");
#endif
}

std::vector<double> MpiWorld::gather(const std::vector<double>& local) const {
  if (!parallel()) return local;
#if GRANCORR_HAVE_MPI
  const int n = count_of(local.size());
  const auto lay = gather_layout(n, rank_, size_);
  std::vector<double> all(lay.total);
  check(MPI_Gatherv(local.data(), n, MPI_DOUBLE, all.data(), lay.counts.data(), lay.displs.data(), MPI_DOUBLE, 0,
                    MPI_COMM_WORLD),
        "MPI_Gatherv");
  return all;
#else
  return local;
#endif
}

std::vector<std::string> MpiWorld::gather(const std::vector<std::string>& local) const {
  if (!parallel()) return local;
#if GRANCORR_HAVE_MPI
  // Sent as one char buffer of NUL-terminated strings (a string may be empty, never contains NUL
  // in our use: paths and messages).
  std::string packed;
  for (const auto& s : local) {
    packed += s;
    packed += '\0';
  }
  const int n = count_of(packed.size());
  const auto lay = gather_layout(n, rank_, size_);
  std::string all(lay.total, '\0');
  check(MPI_Gatherv(packed.data(), n, MPI_CHAR, all.data(), lay.counts.data(), lay.displs.data(), MPI_CHAR, 0,
                    MPI_COMM_WORLD),
        "MPI_Gatherv");
  std::vector<std::string> out;
  std::size_t start = 0;
  for (std::size_t i = 0; i < all.size(); ++i) {
    if (all[i] == '\0') {
      out.emplace_back(all, start, i - start);
      start = i + 1;
    }
  }
  return out;
#else
  return local;
#endif
}

std::vector<double> MpiWorld::broadcast(std::vector<double> v) const {
  if (!parallel()) return v;
#if GRANCORR_HAVE_MPI
  int n = count_of(v.size());
  check(MPI_Bcast(&n, 1, MPI_INT, 0, MPI_COMM_WORLD), "MPI_Bcast");
  v.resize(static_cast<std::size_t>(n));
  check(MPI_Bcast(v.data(), n, MPI_DOUBLE, 0, MPI_COMM_WORLD), "MPI_Bcast");
#endif
  return v;
}

int MpiWorld::all_max(int v) const {
  if (!parallel()) return v;
#if GRANCORR_HAVE_MPI
  int out = v;
  check(MPI_Allreduce(&v, &out, 1, MPI_INT, MPI_MAX, MPI_COMM_WORLD), "MPI_Allreduce");
  return out;
#else
  return v;
#endif
}

std::vector<int> MpiWorld::all_max(std::vector<int> v) const {
#if GRANCORR_HAVE_MPI
  if (parallel())
    check(MPI_Allreduce(MPI_IN_PLACE, v.data(), count_of(v.size()), MPI_INT, MPI_MAX, MPI_COMM_WORLD), "MPI_Allreduce");
#endif
  return v;
}

std::string MpiWorld::first_error(const std::string& mine) const {
  if (!parallel() || all_max(mine.empty() ? 0 : 1) == 0) return mine;
  const auto all = gather(std::vector<std::string>{mine});
  if (rank_ != 0) return mine.empty() ? std::string("failed on another rank") : mine;
  for (const auto& m : all)
    if (!m.empty()) return m;
  return "failed on another rank";  // not reached: some rank had a message
}

void MpiWorld::send([[maybe_unused]] const std::vector<double>& v, [[maybe_unused]] int to) const {
  if (!parallel()) throw std::logic_error("MpiWorld::send without parallel ranks");
#if GRANCORR_HAVE_MPI
  // Tag 1 for the length, 2 for the data; MPI keeps messages between a pair of ranks in order.
  const int n = count_of(v.size());
  check(MPI_Send(&n, 1, MPI_INT, to, 1, MPI_COMM_WORLD), "MPI_Send");
  check(MPI_Send(v.data(), n, MPI_DOUBLE, to, 2, MPI_COMM_WORLD), "MPI_Send");
#endif
}

std::vector<double> MpiWorld::receive([[maybe_unused]] int from) const {
  if (!parallel()) throw std::logic_error("MpiWorld::receive without parallel ranks");
  std::vector<double> v;
#if GRANCORR_HAVE_MPI
  int n = 0;
  check(MPI_Recv(&n, 1, MPI_INT, from, 1, MPI_COMM_WORLD, MPI_STATUS_IGNORE), "MPI_Recv");
  v.resize(static_cast<std::size_t>(n));
  check(MPI_Recv(v.data(), n, MPI_DOUBLE, from, 2, MPI_COMM_WORLD, MPI_STATUS_IGNORE), "MPI_Recv");
#endif
  return v;
}

void MpiWorld::abort(int code) const {
#if GRANCORR_HAVE_MPI
  if (initialised_) MPI_Abort(MPI_COMM_WORLD, code);
#endif
  std::exit(code);
}

RankBlock rank_block(std::size_t n, int rank, int size) {
  if (size < 1 || rank < 0 || rank >= size) throw std::invalid_argument("rank_block: rank outside [0, size)");
  const auto s = static_cast<std::size_t>(size), r = static_cast<std::size_t>(rank);
  const std::size_t base = n / s, extra = n % s;
  RankBlock b;
  b.begin = r * base + std::min(r, extra);
  b.end = b.begin + base + (r < extra ? 1 : 0);
  return b;
}

}  // namespace grancorr::support
