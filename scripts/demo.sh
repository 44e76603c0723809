#!/usr/bin/env bash
# Quick start, command 1: installs what is missing, builds the two programs (release), simulates the
# embedded default scene (2500 grains, nu = 0.8, e = 0.5, mu = 0) and analyses it. Output in out/.
# Prints one line per stage; everything else (apt, cmake, the compiler, the programs) goes to
# out/demo.log. On failure: the failing stage, the log's path and its last lines; exit non-zero.
set -euo pipefail
cd "$(dirname "$0")/.."

mkdir -p out
log=out/demo.log
: > "$log"
sim=build/release/sim/grancorr-sim
ana=build/release/analyze/grancorr-analyze
xi_el=1.418   # 1.013 x the mean diameter 1.4: the binary-collision limit of Eq. 3 (docs/analyses/xi.md)
start=$SECONDS

# stage NAME PICK COMMAND...: runs COMMAND with its output appended to the log, then prints "done",
# the time taken and what the sed -E script PICK prints from that output (its last line), if any.
stage() {
  local name=$1 pick=$2 t0=$SECONDS rc=0 from note=""
  shift 2
  printf 'demo: %-10s' "$name"
  printf '\n=== %s: %s\n' "$name" "$*" >> "$log"
  from=$(($(wc -l < "$log") + 1))
  "$@" >> "$log" 2>&1 || rc=$?
  if ((rc != 0)); then
    printf 'FAILED (exit %d)\n' "$rc"
    printf 'demo: stage "%s" failed; full log: %s. Its last lines:\n' "$name" "$log" >&2
    tail -n 15 "$log" | sed 's/^/  | /' >&2
    exit "$rc"
  fi
  if [[ -n $pick ]]; then
    note=$(tail -n "+$from" "$log" | sed -E -n "$pick" | tail -n 1 | cut -c1-110) || true
  fi
  printf 'done (%3d s)%s\n' $((SECONDS - t0)) "${note:+  $note}"
}

stage install   's/^(install-deps: .*)/\1/p' bash scripts/install-deps.sh
stage configure '' cmake --preset release
stage build     '' cmake --build --preset release --target grancorr-sim grancorr-analyze
stage simulate  's/.*recorded window: (T = [^,]*, p = [^,]*, tau = [^,]*, tau\/p = [^,]*),.*/\1/p' \
  "$sim" run -o out/demo.h5
stage corr      's/^# Eq. 3 over (.*): xi\(C\) = ([0-9.]+).*/C(l) by Eq. 2; Eq. 3 over \1: xi = \2/p' \
  "$ana" corr out/demo.h5 -o out/demo-results.h5
stage xi        's/^integral_ratio +([0-9.]+) +([0-9.]+) .* ([0-9.]+ ± [0-9.]+) +([a-z-]+) *$/xi = \1 ± \2, xi\/xi_el = \3: \4 regime/p' \
  "$ana" xi out/demo-results.h5 --xi-el "$xi_el"
stage aniso     's/^Eq. 5: (a0 = [0-9.]+ ± [0-9.]+).*(theta0 = [-0-9.]+ ± [0-9.]+ rad).*/\1, \2/p' \
  "$ana" aniso out/demo-results.h5
stage forces    's/^ *f_max += ([^(]*).*/f_max = \1/p' \
  "$ana" forces out/demo.h5 -o out/demo-results.h5
stage plot      '' "$ana" plot out/demo-results.h5 --out out/plots
stage snapshot  '' "$ana" snapshot out/demo.h5 -o out/snapshot.png
echo "demo: finished in $((SECONDS - start)) s: trajectory out/demo.h5, results out/demo-results.h5," \
  "figures out/plots/ and out/snapshot.png, log $log"
