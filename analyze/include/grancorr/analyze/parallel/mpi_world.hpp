#pragma once
// The MPI world of one grancorr-analyze process (scale-out): the only file that calls
// MPI. Built with MPI (GRANCORR_HAVE_MPI, from the grancorr_mpi target) and launched by mpirun,
// it initialises MPI; otherwise (plain run, or a build without MPI) it is rank 0 of 1 and every
// collective below is the identity, so callers need no #if of their own.
//
// Who uses it: main.cpp owns the one MpiWorld and puts a pointer in CommandContext::mpi. A command
// that distributes work (corr: frame blocks; batch: runs) is listed as MPI-aware in main.cpp and
// runs on every rank; every other command runs on rank 0 only (main skips its parse on the other
// ranks, so they go straight to MPI_Finalize). Under MPI no process may fork (OpenMPI and fork mix
// badly): MPI-aware commands work in-process.
//
// Errors: collectives must be reached by every rank. A rank whose part of the work failed must
// still take part (agree on the outcome first with first_error) before throwing, or the others
// wait forever. main prints an exception's message on rank 0 only (an error on the same input
// would otherwise appear once per rank), so a failure that may happen on one rank alone is
// brought to rank 0 with first_error; the other ranks end with exit code 2 and no message.
#include <cstddef>
#include <string>
#include <vector>

namespace grancorr::analyze {

class MpiWorld {
 public:
  // MPI_Init_thread (MPI_THREAD_FUNNELED: only the main thread calls MPI; worker threads compute)
  // only when built with MPI and the environment shows mpirun (OMPI_COMM_WORLD_SIZE or PMIX_RANK).
  // Throws std::runtime_error when MPI_Init fails, and in a build without MPI launched by mpirun
  // as several processes (each would do all the work).
  MpiWorld(int* argc, char*** argv);
  // A serial world (rank 0 of 1) that never starts MPI: for a command run in-process by another
  // (run_subcommand), whose context has no MpiWorld.
  MpiWorld() = default;
  ~MpiWorld();  // MPI_Finalize if it initialised
  MpiWorld(const MpiWorld&) = delete;
  MpiWorld& operator=(const MpiWorld&) = delete;

  [[nodiscard]] int rank() const noexcept { return rank_; }
  [[nodiscard]] int size() const noexcept { return size_; }
  [[nodiscard]] bool parallel() const noexcept { return size_ > 1; }
  // Ranks on this node (shared memory), for a default thread count of cores / node_size().
  [[nodiscard]] int node_size() const noexcept { return node_size_; }
  // True when this binary was built with MPI (whether or not launched by mpirun).
  [[nodiscard]] static bool built_with_mpi() noexcept;

  void barrier() const;
  // Concatenation of every rank's vector, in rank order, at rank 0 (empty on the other ranks).
  [[nodiscard]] std::vector<double> gather(const std::vector<double>& local) const;
  // The same for strings (e.g. paths, error messages), in rank order, at rank 0.
  [[nodiscard]] std::vector<std::string> gather(const std::vector<std::string>& local) const;
  // Rank 0's vector on every rank.
  [[nodiscard]] std::vector<double> broadcast(std::vector<double> v) const;
  // The largest v over all ranks, on every rank (e.g. to agree on an exit code or a failure).
  [[nodiscard]] int all_max(int v) const;
  // Collective: "" on every rank when no rank has a message; otherwise the first non-empty
  // message in rank order at rank 0, and this rank's own message (or "failed on another rank")
  // on the others.
  [[nodiscard]] std::string first_error(const std::string& mine) const;
  // Point to point, blocking, in order between a pair of ranks (for streaming results to rank 0
  // without holding every rank's data there at once). Not for use when !parallel().
  void send(const std::vector<double>& v, int to) const;
  [[nodiscard]] std::vector<double> receive(int from) const;

 private:
  bool initialised_ = false;
  int rank_ = 0;
  int size_ = 1;
  int node_size_ = 1;
};

// Contiguous block [begin, end) of n items for a rank of size ranks; the first n % size ranks get
// one more item, so blocks follow each other in rank order and cover [0, n) exactly.
struct RankBlock {
  std::size_t begin = 0;
  std::size_t end = 0;
};
[[nodiscard]] RankBlock rank_block(std::size_t n, int rank, int size);

}  // namespace grancorr::analyze
