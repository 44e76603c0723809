#!/usr/bin/env bash
# Quick start, command 2: installs what is missing, builds, and runs the whole test suite (ctest).
# Usage: bash scripts/test.sh [PRESET]   (release by default; also debug, sanitize, ci, ci-sanitize)
set -euo pipefail
cd "$(dirname "$0")/.."
preset=${1:-release}
bash scripts/install-deps.sh --with-tests
bash scripts/build.sh "$preset"
ctest --preset "$preset"
