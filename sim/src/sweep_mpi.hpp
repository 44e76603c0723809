#pragma once
// The MPI side of a sweep: whether this process was started by mpirun, its rank, and the one
// collective a sweep needs (an element-wise max of per-run results). Without MPI in the build, or
// when not started by mpirun, a world of one rank.
#include <vector>

namespace grancorr::sim {

// Rank and size from the launcher's environment (OpenMPI, PMIx, PMI), before MPI_Init: lets the
// checks that may fail run before any rank joins a collective.
struct LaunchInfo {
  int rank = 0, size = 1;
  bool under_mpirun = false;
};
LaunchInfo launch_info();
// Whether this build can join an MPI world (GRANCORR_HAVE_MPI).
bool mpi_built() noexcept;

class MpiWorld {
 public:
  MpiWorld();  // MPI_Init when built with MPI and started by mpirun
  ~MpiWorld();  // MPI_Finalize
  MpiWorld(const MpiWorld&) = delete;
  MpiWorld& operator=(const MpiWorld&) = delete;
  [[nodiscard]] int rank() const noexcept { return rank_; }
  [[nodiscard]] int size() const noexcept { return size_; }
  // Every rank gets the element-wise maximum over ranks (a barrier, too).
  void max_all(std::vector<int>& values) const;
  // Ends every rank (after an error on one of them, which the others would wait for forever).
  [[noreturn]] void abort(int code) const;

 private:
  bool active_ = false;
  int rank_ = 0, size_ = 1;
};

}  // namespace grancorr::sim
