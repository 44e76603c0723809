# Benchmark programs: built with the project, run by hand or by scripts/bench.sh; they print tables.
