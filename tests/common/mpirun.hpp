#pragma once
// The launcher prefix for running a grancorr program under MPI in tests: the mpiexec found by
// CMake (GRANCORR_MPIEXEC, only defined when built with MPI) with 2 ranks on one machine. The
// environment lets OpenMPI run as root (containers, CI), start its ranks without ssh and without a
// network, and avoids the cross-memory-attach copy that containers forbid.
#include <string>

namespace grancorr::test {

inline std::string mpirun_prefix([[maybe_unused]] int ranks) {
#ifdef GRANCORR_MPIEXEC
  return "OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 OMPI_MCA_plm=isolated "
         "OMPI_MCA_btl_vader_single_copy_mechanism=none OMPI_MCA_btl=self,vader OMPI_MCA_rmaps_base_oversubscribe=1 " +
         std::string(GRANCORR_MPIEXEC) + " --allow-run-as-root --oversubscribe -n " + std::to_string(ranks) + " ";
#else
  return "";
#endif
}

}  // namespace grancorr::test
