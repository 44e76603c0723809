#!/usr/bin/env bash
# Quick start, command 1: installs what is missing, builds in release mode, simulates the embedded
# default scene (2500 grains, nu = 0.8, e = 0.5, mu = 0; about a minute) and analyses it. Output in out/.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
bash scripts/build.sh release
sim=build/release/sim/grancorr-sim
ana=build/release/analyze/grancorr-analyze
mkdir -p out
"$sim" run -o out/demo.h5
"$ana" corr out/demo.h5 -o out/demo-results.h5
"$ana" xi out/demo-results.h5
"$ana" aniso out/demo-results.h5
"$ana" forces out/demo.h5 -o out/demo-results.h5
"$ana" plot out/demo-results.h5 --out out/plots
"$ana" snapshot out/demo.h5 -o out/snapshot.png
echo "demo: trajectory out/demo.h5, results out/demo-results.h5, figures out/plots/ and out/snapshot.png"
