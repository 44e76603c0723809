#!/bin/sh
# Simulator benchmarks. Usage: scripts/bench_sim.sh [build-dir]   (default build/release)
# Prints the tables of tests/bench/bench_sim.cpp; each table starts with the command that made it.
set -e
B=${1:-build/release}
"$B/tests/bench/bench_sim" --sizes 1000 10000 --steps 100 --warm 100 --threads
# Two threads, each way of splitting the giant cluster side by side (10⁴ tiled 2 × 2 from 2500):
"$B/tests/bench/bench_sim" --sizes 2500 10000 --steps 60 --warm 30 --max-pack 2500 --threads --split team alone auto
# Cost against N side by side (10⁵ grains tiled 4 × 4 from a packing of 6250, see bench_sim.cpp):
"$B/tests/bench/bench_sim" --sizes 1000 10000 100000 --steps 20 --warm 20 --stages
# Dense flow at ν = 0.84 with the contact compliance (docs/physics.md, "Compliance"):
"$B/tests/bench/bench_sim" --sizes 10000 --nu 0.84 --max-pack 2500 --steps 100 --warm 100 --compliance 0.01
# Run time against error over long windows, N = 1000 (docs/physics.md, "Run time against error"):
"$B/tests/bench/bench_sim" --errors --error-nu 0.6 --seeds 16 --dt-factors 0.25 0.5 1 2 4 8
"$B/tests/bench/bench_sim" --errors --error-nu 0.8 --seeds 16
"$B/tests/bench/bench_sim" --errors --error-nu 0.8 --seeds 16 --error-cases 0.5 1e-6 1 1e-4 2 1e-3 2 1e-2
"$B/tests/bench/bench_sim" --errors --error-nu 0.8 --seeds 16 --error-cases 0.5 1e-6 1 1e-4 1 1e-2 2 1e-2
"$B/tests/bench/bench_sim" --errors --error-nu 0.8 --seeds 16 --error-cases 0.5 1e-6 1 1e-3 2 1e-3
"$B/tests/bench/bench_sim" --errors --error-nu 0.8 --error-grains 10000 --max-pack 2500 --warmup-strain 3 --window-strain 4 \
  --error-cases 1 1e-4 1 1e-2 2 1e-3 2 1e-2
"$B/tests/bench/bench_sim" --errors --error-nu 0.83 --seeds 2 --window-strain 5
# Paper-scale state (10⁴ grains, ν = 0.8, e = 0.5, warm-up strain 10, 5000 recorded steps):
time "$B/sim/grancorr-sim" run -q -N 10000 --packing-fraction 0.8 -e 0.5 --warmup-strain 10 --frames 5000 \
  --record-every 1 --elements observables -o /tmp/grancorr-paper-scale.h5
