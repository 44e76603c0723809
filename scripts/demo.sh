#!/usr/bin/env bash
# Quick start, command 1: installs what is missing, builds in release mode, and runs the main job
# on the embedded defaults. Output goes to out/.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
bash scripts/build.sh release
bin=build/release
mkdir -p out
"$bin/tests/integration/grancorr-sample-writer" out/sample.h5 200 20
"$bin/analyze/grancorr-analyze" info out/sample.h5
