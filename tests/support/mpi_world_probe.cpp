// Exercises every MpiWorld collective with values that identify their rank, and prints what rank 0
// received, for test_mpi_world under mpirun (a test cannot run itself under mpirun).
#include <cstdio>
#include <string>
#include <vector>

#include "grancorr/support/mpi_world.hpp"

int main(int argc, char** argv) {
  grancorr::support::MpiWorld w(&argc, &argv);
  const int r = w.rank();
  // Rank r contributes r + 1 values 10 r + i: sizes differ, so the offsets are exercised.
  std::vector<double> mine;
  for (int i = 0; i <= r; ++i) mine.push_back(10.0 * r + i);
  const auto all = w.gather(mine);
  std::vector<std::string> words(static_cast<std::size_t>(r) + 1, "r" + std::to_string(r));
  words.emplace_back("");  // empty strings survive
  const auto all_words = w.gather(words);
  const auto b = w.broadcast(r == 0 ? std::vector<double>{3.5, -1.0} : std::vector<double>{});
  const int mx = w.all_max(r == 0 ? 0 : 7 + r);
  const auto mxv = w.all_max(std::vector<int>{r, -r, 5 * r});  // element-wise
  const grancorr::support::LaunchInfo launch = grancorr::support::launch_info();
  std::vector<double> streamed;
  if (w.parallel()) {
    if (r == 1) w.send({1.25, 2.5, 5.0}, 0);
    if (r == 0) streamed = w.receive(1);
  }
  const auto none = w.first_error("");
  const auto err = w.first_error(r == 1 ? "bad frame on rank 1" : "");
  w.barrier();
  if (r == 0) {
    std::printf("size %d node_size %d built %d\ngather", w.size(), w.node_size(), w.built_with_mpi() ? 1 : 0);
    for (double v : all) std::printf(" %g", v);
    std::printf("\nwords");
    for (const auto& s : all_words) std::printf(" [%s]", s.c_str());
    std::printf("\nbroadcast");
    for (double v : b) std::printf(" %g", v);
    std::printf("\nall_max %d\nall_max_v %d %d %d\nlaunch %d %d %d", mx, mxv[0], mxv[1], mxv[2], launch.rank,
                launch.size, launch.under_mpirun ? 1 : 0);
    std::printf("\nfirst_error [%s] [%s]\nstreamed", none.c_str(), err.c_str());
    for (double v : streamed) std::printf(" %g", v);
    std::printf("\n");
  } else if (!all.empty() || !all_words.empty() || b.size() != 2 || b[0] != 3.5 || mx != 7 + w.size() - 1 ||
             !none.empty() || err.empty() || mxv != std::vector<int>{w.size() - 1, 0, 5 * (w.size() - 1)} ||
             launch.rank != r || launch.size != w.size()) {
    std::printf("rank %d: wrong collective result\n", r);
    return 1;
  }
  return 0;
}
