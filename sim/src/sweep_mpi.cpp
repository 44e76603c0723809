#include "sweep_mpi.hpp"

#include <cstdlib>
#include <string>

#if GRANCORR_HAVE_MPI
// The C API only (the C++ bindings are deprecated and not linked).
#define OMPI_SKIP_MPICXX 1
#define MPICH_SKIP_MPICXX 1
#include <mpi.h>
#endif

namespace grancorr::sim {

namespace {
int env_int(const char* name, int fallback) {
  const char* v = std::getenv(name);
  return v && *v ? std::atoi(v) : fallback;
}
}  // namespace

LaunchInfo launch_info() {
  LaunchInfo l;
  for (const auto& [rank, size] : {std::pair{"OMPI_COMM_WORLD_RANK", "OMPI_COMM_WORLD_SIZE"},
                                   std::pair{"PMIX_RANK", "PMIX_SIZE"}, std::pair{"PMI_RANK", "PMI_SIZE"}}) {
    if (std::getenv(rank) && std::getenv(size)) {
      l.rank = env_int(rank, 0);
      l.size = env_int(size, 1);
      l.under_mpirun = true;
      break;
    }
  }
  return l;
}

bool mpi_built() noexcept {
#if GRANCORR_HAVE_MPI
  return true;
#else
  return false;
#endif
}

MpiWorld::MpiWorld() {
#if GRANCORR_HAVE_MPI
  // Only under mpirun: a singleton MPI_Init would start a runtime for nothing (or fail offline).
  if (!launch_info().under_mpirun) return;
  MPI_Init(nullptr, nullptr);
  active_ = true;
  MPI_Comm_rank(MPI_COMM_WORLD, &rank_);
  MPI_Comm_size(MPI_COMM_WORLD, &size_);
#endif
}

MpiWorld::~MpiWorld() {
#if GRANCORR_HAVE_MPI
  if (active_) MPI_Finalize();
#endif
}

void MpiWorld::max_all(std::vector<int>& values) const {
#if GRANCORR_HAVE_MPI
  if (active_)
    MPI_Allreduce(MPI_IN_PLACE, values.data(), static_cast<int>(values.size()), MPI_INT, MPI_MAX, MPI_COMM_WORLD);
#else
  (void)values;
#endif
}

void MpiWorld::abort(int code) const {
#if GRANCORR_HAVE_MPI
  if (active_) MPI_Abort(MPI_COMM_WORLD, code);
#endif
  std::exit(code);
}

}  // namespace grancorr::sim
