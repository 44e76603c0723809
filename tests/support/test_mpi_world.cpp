// MpiWorld (support/mpi_world.hpp): the launcher's environment, the rank blocks, the serial world,
// and (built with MPI) every collective under mpirun with 2 ranks.
#include <catch2/catch.hpp>
#include <cstdlib>
#include <string>
#include <vector>

#include "common/mpirun.hpp"
#include "common/run_command.hpp"
#include "grancorr/support/mpi_world.hpp"

using namespace grancorr::support;

TEST_CASE("rank_block: contiguous blocks in rank order cover all n items and differ in size by at most one", "[mpi]") {
  for (std::size_t n : {0u, 1u, 5u, 7u, 100u}) {
    for (int size : {1, 2, 3, 8}) {
      std::size_t next = 0;
      for (int r = 0; r < size; ++r) {
        const auto b = rank_block(n, r, size);
        CHECK(b.begin == next);
        CHECK(b.end >= b.begin);
        const std::size_t len = b.end - b.begin;
        CHECK((len == n / static_cast<std::size_t>(size) || len == n / static_cast<std::size_t>(size) + 1));
        next = b.end;
      }
      CHECK(next == n);
    }
  }
  CHECK(rank_block(7, 0, 3).end == 3);  // 7 = 3 + 2 + 2: the first 7 % 3 ranks take one more
  CHECK(rank_block(7, 2, 3).begin == 5);
  CHECK_THROWS_AS(rank_block(5, 2, 2), std::invalid_argument);
}

TEST_CASE("MpiWorld outside mpirun is rank 0 of 1 and its collectives are the identity", "[mpi]") {
  int argc = 1;
  char name[] = "test";
  char* args[] = {name, nullptr};
  char** argv = args;
  MpiWorld w(&argc, &argv);  // ctest does not set OMPI_COMM_WORLD_SIZE: MPI is not started
  CHECK(w.rank() == 0);
  CHECK(w.size() == 1);
  CHECK_FALSE(w.parallel());
  CHECK(w.gather(std::vector<double>{1.0, 2.0}) == std::vector<double>{1.0, 2.0});
  CHECK(w.gather(std::vector<std::string>{"a", ""}) == std::vector<std::string>{"a", ""});
  CHECK(w.broadcast({4.0}) == std::vector<double>{4.0});
  CHECK(w.all_max(3) == 3);
  CHECK(w.all_max(std::vector<int>{2, -1}) == std::vector<int>{2, -1});
  CHECK(w.first_error("x") == "x");
  CHECK(w.first_error("").empty());
  w.barrier();
  CHECK_THROWS_AS(w.send({1.0}, 0), std::logic_error);
}

#ifdef GRANCORR_MPIEXEC
TEST_CASE("MpiWorld under mpirun -n 2: gather in rank order and broadcast and all_max and send/receive", "[mpi]") {
  const auto r = grancorr::test::run_command(grancorr::test::mpirun_prefix(2) + GRANCORR_MPI_PROBE_EXE);
  INFO(r.output);
  REQUIRE(r.exit_code == 0);
  CHECK(r.output.find("size 2 node_size 2 built 1\n") != std::string::npos);
  CHECK(r.output.find("gather 0 10 11\n") != std::string::npos);
  CHECK(r.output.find("words [r0] [] [r1] [r1] []\n") != std::string::npos);
  CHECK(r.output.find("broadcast 3.5 -1\n") != std::string::npos);
  CHECK(r.output.find("all_max 8\n") != std::string::npos);
  CHECK(r.output.find("all_max_v 1 0 5\n") != std::string::npos);
  CHECK(r.output.find("launch 0 2 1\n") != std::string::npos);
  CHECK(r.output.find("first_error [] [bad frame on rank 1]\n") != std::string::npos);
  CHECK(r.output.find("streamed 1.25 2.5 5\n") != std::string::npos);
}
#endif

TEST_CASE("launch_info reads the launchers' environment (OpenMPI, PMIx, PMI) without MPI", "[mpi]") {
  // ctest sets none of them.
  const auto plain = launch_info();
  CHECK_FALSE(plain.under_mpirun);
  CHECK(plain.rank == 0);
  CHECK(plain.size == 1);
  ::setenv("PMI_RANK", "3", 1);
  ::setenv("PMI_SIZE", "4", 1);
  auto l = launch_info();
  CHECK(l.under_mpirun);
  CHECK(l.rank == 3);
  CHECK(l.size == 4);
  ::setenv("OMPI_COMM_WORLD_RANK", "1", 1);  // OpenMPI's own first
  ::setenv("OMPI_COMM_WORLD_SIZE", "2", 1);
  l = launch_info();
  CHECK(l.rank == 1);
  CHECK(l.size == 2);
  for (const char* v : {"PMI_RANK", "PMI_SIZE", "OMPI_COMM_WORLD_RANK", "OMPI_COMM_WORLD_SIZE"}) ::unsetenv(v);
  CHECK_FALSE(launch_info().under_mpirun);
}

TEST_CASE("MpiWorld in a build without MPI refuses to run as several mpirun processes", "[mpi]") {
  if (MpiWorld::built_with_mpi()) return;  // with MPI the variable would start MPI: see the mpirun case
  int argc = 1;
  char name[] = "test";
  char* args[] = {name, nullptr};
  char** argv = args;
  ::setenv("OMPI_COMM_WORLD_SIZE", "2", 1);
  CHECK_THROWS_WITH(MpiWorld(&argc, &argv), Catch::Contains("built without MPI"));
  ::setenv("OMPI_COMM_WORLD_SIZE", "1", 1);  // one process: plainly serial
  CHECK(MpiWorld(&argc, &argv).size() == 1);
  ::unsetenv("OMPI_COMM_WORLD_SIZE");
}
