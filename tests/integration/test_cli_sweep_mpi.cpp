// grancorr-sim sweep under mpirun with 2 ranks: the ranks split the runs (i % 2) and the files
// equal those of a serial sweep bit for bit; rank 0 writes the manifest. Registered only when the
// build has MPI (GRANCORR_WITH_MPI) and an mpiexec was found.
#include <catch2/catch.hpp>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "common/run_command.hpp"
#include "common/temp_dir.hpp"
#include "grancorr/formats/sweep_manifest.hpp"
#include "test_cli_sweep_support.hpp"

using namespace grancorr;
using namespace grancorr::test;
namespace fs = std::filesystem;

TEST_CASE("sweep under mpirun -n 2 gives the files of a serial sweep", "[integration][sweep][mpi]") {
  TempDir tmp;
  const std::string serial = tmp.file("serial"), parallel = tmp.file("mpi");
  REQUIRE(run_command(sim_exe + " sweep" + sweep_grid + sweep_common + " -j 1 --out " + serial).exit_code == 0);
  // Running as root in a container: the flags OpenMPI needs there, loopback only.
  const std::string env =
      "OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 OMPI_MCA_plm=isolated "
      "OMPI_MCA_btl_vader_single_copy_mechanism=none OMPI_MCA_btl=self,vader ";
  const auto r = run_command(env + GRANCORR_MPIEXEC " --allow-run-as-root --oversubscribe -n 2 " + sim_exe + " sweep" +
                             sweep_grid + sweep_common + " --out " + parallel);
  INFO(r.output);
  REQUIRE(r.exit_code == 0);
  const formats::SweepManifest m = formats::read_sweep_manifest(parallel + "/sweep.json");
  REQUIRE(m.runs.size() == 4);
  for (int i = 0; i < 4; ++i) {
    CHECK(m.runs[i].status == formats::SweepRunStatus::done);
    check_same_run(serial + "/" + sweep_names[i], parallel + "/" + sweep_names[i]);
    // Run i was done by rank i % 2 (each run's log says which rank started it).
    std::ifstream log(fs::path(parallel + "/" + sweep_names[i]).replace_extension(".log"));
    std::ostringstream text;
    text << log.rdbuf();
    CHECK_THAT(text.str(), Catch::Contains(" rank " + std::to_string(i % 2) + " of 2 starting: "));
  }
  // A second MPI sweep finds everything done.
  const auto again = run_command(env + GRANCORR_MPIEXEC " --allow-run-as-root --oversubscribe -n 2 " + sim_exe +
                                 " sweep" + sweep_grid + sweep_common + " --out " + parallel);
  CHECK(again.exit_code == 0);
  CHECK_THAT(again.output, Catch::Contains("4 done, 0 failed, 0 pending"));
}
