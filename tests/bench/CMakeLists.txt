# Benchmark programs: built with the project, run by hand or by scripts/bench.sh; they print tables.
# ξ estimators: bias and spread against noise and run length (table in docs/analyses/xi.md).
add_executable(bench_xi bench_xi.cpp)
target_link_libraries(bench_xi PRIVATE grancorr_analyze CLI11::CLI11)
grancorr_warnings(bench_xi)
# Force–force correlation: direct pair rates; FFT vs direct error/time per scheme and grid.
add_executable(bench_corr bench_corr.cpp)
target_link_libraries(bench_corr PRIVATE grancorr_analyze CLI11::CLI11)
grancorr_warnings(bench_corr)
add_executable(bench_corr_fft bench_corr_fft.cpp)
target_link_libraries(bench_corr_fft PRIVATE grancorr_analyze CLI11::CLI11)
grancorr_warnings(bench_corr_fft)
add_executable(bench_corr_e2e bench_corr_e2e.cpp)
target_link_libraries(bench_corr_e2e PRIVATE grancorr_formats CLI11::CLI11)
grancorr_warnings(bench_corr_e2e)
# Simulator: time per step against N, sweep rate, threads, tolerance/dt table.
add_executable(bench_sim bench_sim.cpp)
target_link_libraries(bench_sim PRIVATE grancorr_sim CLI11::CLI11 fmt::fmt)
grancorr_warnings(bench_sim)
# Cluster solvers (pgs, nncg) side by side on the same steady states (docs/measurements/solver.md).
add_executable(bench_solver bench_solver.cpp)
target_link_libraries(bench_solver PRIVATE grancorr_sim CLI11::CLI11 fmt::fmt)
grancorr_warnings(bench_solver)
# Import of LAMMPS dumps: MB/s of dump text and peak memory (docs/measurements/import.md).
add_executable(bench_import bench_import.cpp)
target_link_libraries(bench_import PRIVATE grancorr_analyze CLI11::CLI11)
grancorr_warnings(bench_import)
# ξ estimators on real runs: long reference and short runs per state (issue 20; docs/measurements/xi-estimators.md).
add_executable(bench_xi_real bench_xi_real.cpp)
target_link_libraries(bench_xi_real PRIVATE grancorr_analyze grancorr_formats CLI11::CLI11 fmt::fmt)
grancorr_warnings(bench_xi_real)
# bench_sim and tests/bench/anchor_ab.sh: --help, bad options, bench_sim's steady-state timing table on
# tiny runs (its columns, the warm-up rule's two outcomes), anchor_ab.sh's skip without LAMMPS and its
# arithmetic on a stand-in LAMMPS (tests/bench/check/). A few CPU seconds.
add_test(NAME bench.sim_cli
         COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/check/test_bench_cli.sh ${CMAKE_SOURCE_DIR} ${CMAKE_BINARY_DIR}
                 ${CMAKE_CURRENT_BINARY_DIR}/bench-cli)
set_tests_properties(bench.sim_cli PROPERTIES TIMEOUT 300 PASS_REGULAR_EXPRESSION "all checks passed"
                                              FAIL_REGULAR_EXPRESSION "FAIL:")
