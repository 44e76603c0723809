#!/usr/bin/env bash
# Installs a configured build into a temporary prefix and builds a small consumer project against
# it with find_package(grancorr): proves the installed headers, libraries and package config.
set -euo pipefail
cd "$(dirname "$0")/.."
build=${1:-build/release}
prefix=$(mktemp -d)
consumer=$(mktemp -d)
trap 'rm -rf "$prefix" "$consumer"' EXIT
cmake --install "$build" --prefix "$prefix" > /dev/null
test -x "$prefix/bin/grancorr-analyze"
cat > "$consumer/CMakeLists.txt" <<'CM'
cmake_minimum_required(VERSION 3.25)
project(consumer CXX)
set(CMAKE_CXX_STANDARD 20)
find_package(grancorr REQUIRED)
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE grancorr::formats grancorr::support)
CM
cat > "$consumer/main.cpp" <<'CPP'
#include <cstdio>
#include "grancorr/formats/lees_edwards.hpp"
#include "grancorr/formats/version.hpp"
#include "grancorr/support/block_statistics.hpp"
#include "grancorr/support/mpi_world.hpp"
#include "grancorr/support/worker_team.hpp"
#include <atomic>
int main() {
  grancorr::formats::LeesEdwardsBox box{10.0, 10.0, 0.0};
  std::printf("grancorr %s: half box %.1f\n", grancorr::formats::version(), box.max_unique_separation());
  std::atomic<int> calls{0};
  grancorr::support::WorkerTeam team(2);
  team.run([&](int) { calls.fetch_add(1); });
  const grancorr::support::MpiWorld serial;
  std::printf("support: team of %d ran %d calls, block length %.0f for tau 1.5, rank %d of %d\n", team.size(),
              calls.load(), grancorr::support::min_block_length(1.5), serial.rank(), serial.size());
  return box.max_unique_separation() == 5.0 && calls == 2 && grancorr::support::min_block_length(1.5) == 3.0 ? 0 : 1;
}
CPP
cmake -S "$consumer" -B "$consumer/build" -DCMAKE_PREFIX_PATH="$prefix" > /dev/null
cmake --build "$consumer/build" > /dev/null
"$consumer/build/consumer"
echo "check-install: find_package(grancorr) works"
