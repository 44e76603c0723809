#pragma once
// The MPI world of one grancorr process (scale-out), and the only code that calls MPI.
// Built with MPI (GRANCORR_HAVE_MPI, from the grancorr_mpi target, private to this library) and
// launched by mpirun, it initialises MPI; otherwise (a plain run, or a build without MPI) it is
// rank 0 of 1 and every collective below is the identity, so callers need no #if of their own.
//
// Who uses it: grancorr-analyze's main owns one for the whole process (corr splits frame blocks,
// batch splits runs; every other command runs on rank 0 only); grancorr-sim sweep makes one once
// its input is checked (runs split over ranks). MPI is started only under a launcher, so a
// plain run never starts an MPI runtime. With MPI, only the thread that made the world may call
// it (MPI_THREAD_FUNNELED): worker threads compute, they do not communicate.
//
// Errors: collectives must be reached by every rank. A rank whose part of the work failed must
// still take part (agree on the outcome first with first_error) before throwing, or the others
// wait forever; a rank that cannot go on alone ends all of them with abort().
#include <cstddef>
#include <string>
#include <vector>

namespace grancorr::support {

// Rank and size from the launcher's environment (OpenMPI, PMIx, PMI), without MPI: lets the
// checks that may reject the input run before any rank joins a collective, and tells a build
// without MPI that it was started as several processes.
struct LaunchInfo {
  int rank = 0, size = 1;
  bool under_mpirun = false;
};
[[nodiscard]] LaunchInfo launch_info();

class MpiWorld {
 public:
  // MPI_Init_thread (MPI_THREAD_FUNNELED) only when built with MPI and launch_info() shows a
  // launcher; argc and argv may be null. Throws std::runtime_error when MPI_Init fails, and in a
  // build without MPI launched as several processes (each would do all the work, into the same
  // files).
  MpiWorld(int* argc, char*** argv);
  // A serial world (rank 0 of 1) that never starts MPI: for a command run in-process by another
  // (analyze's run_subcommand), whose context has no world.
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
  // The element-wise maximum over ranks, on every rank (equal lengths on all ranks; e.g. per-run
  // results where a rank leaves the runs it does not own at a value below every result).
  [[nodiscard]] std::vector<int> all_max(std::vector<int> v) const;
  // Collective: "" on every rank when no rank has a message; otherwise the first non-empty
  // message in rank order at rank 0, and this rank's own message (or "failed on another rank")
  // on the others.
  [[nodiscard]] std::string first_error(const std::string& mine) const;
  // Point to point, blocking, in order between a pair of ranks (for streaming results to rank 0
  // without holding every rank's data there at once). Not for use when !parallel().
  void send(const std::vector<double>& v, int to) const;
  [[nodiscard]] std::vector<double> receive(int from) const;
  // Ends every rank with `code` (MPI_Abort; std::exit without MPI): after an error on one rank
  // that the others would wait for forever.
  [[noreturn]] void abort(int code) const;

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

}  // namespace grancorr::support
