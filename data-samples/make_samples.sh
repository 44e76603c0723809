#!/bin/sh
# Regenerates the data samples of this directory (see README.md). Usage: make_samples.sh [grancorr-sim]
set -e
SIM=${1:-../build/release/sim/grancorr-sim}
cd "$(dirname "$0")"
common="-N 300 --frames 200 --record-every 10 --float32 --compression 6 --seed 1 -q"
$SIM run $common --packing-fraction 0.30 -e 0.9 --warmup-strain 5 -o dilute_nu0.30_e0.9_mu0.h5
$SIM run $common --packing-fraction 0.70 -e 0.5 --warmup-strain 5 -o transition_nu0.70_e0.5_mu0.h5
$SIM run $common --packing-fraction 0.80 -e 0.5 --warmup-strain 5 -o dense_nu0.80_e0.5_mu0.h5
$SIM run $common --packing-fraction 0.76 -e 0.0 --friction 0.5 --warmup-strain 5 -o frictional_nu0.76_e0_mu0.5.h5
