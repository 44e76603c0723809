#!/bin/sh
# The LAMMPS speed anchor side by side with grancorr-sim (docs/measurements/sim-speed.md,
# docs/references.md#speed-anchors): both pinned to one vCPU, alternated A/B, each timing a steady
# window, and the ratio grancorr/LAMMPS of CPU seconds per unit strain per pair. LAMMPS is optional:
# without it the script says so and exits 77 (skipped).
set -eu

usage() {
  cat <<'EOF'
Usage: tests/bench/anchor_ab.sh [OPTIONS]

Times LAMMPS (tests/bench/lammps/shear2d.in: soft frictionless discs, gran/hooke, k_n = 1e5,
dt = t_c/20, e = 0.5 for the pair of two mean-mass grains) and grancorr's bench_sim at the same
state (nu = 0.8, e = 0.5, mu = 0, shear rate 1, grancorr's grain sizes), one after the other on one
pinned vCPU, PAIRS times per size, in the order A B, B A, A B, ... (A = LAMMPS, B = grancorr) so
that a drift of the host's load falls on both. Each run times a steady window:
  LAMMPS:   its warm-up run (--lammps-warm strain after a compression from a square lattice), then a
            timed run of --timed strain: CPU s = its "Loop time" x its "% CPU use".
  grancorr: bench_sim's timing row (warm-up until p has its plateau, then --timed strain): its
            cpu_s/strain column (CPU of the steps, the per-step observables of the table left out).
Prints per pair both CPU s per unit strain, their ratio grancorr/LAMMPS, p and T of both timed
windows, and per size the ratio's median and range over the pairs.

Options:
  --sizes "N ..."     grain counts (default "10000"); LAMMPS places side^2 grains with side =
                      round(sqrt N), so give squares (1024, 10000, ...); grancorr uses the same count
  --pairs K           A/B pairs per size (default 3; >= 1)
  --cpu C             the vCPU both are pinned to with taskset (default 1)
  --timed S           strain of both timed windows (default 1)
  --lammps-warm S     LAMMPS warm-up strain after the compression (default 2)
  --skin X            LAMMPS neighbour skin (default 0.8, the best of 0.1-1.2 at 1e4 grains:
                      the shearing box forces rebuilds, docs/measurements/lammps-anchor.md)
  --bench-args "..."  more bench_sim options for the grancorr rows (e.g. "--dt 0.002 --tolerance 1e-4";
                      default none: the scene's defaults)
  --build DIR         build directory with tests/bench/bench_sim (default build/release)
  --logs DIR          keep the runs' logs there (default: a temporary directory, removed)
  --nice N            niceness of both (default 10; the host is shared)
  -h, --help          this text

Environment: LMP (default lmp) is the LAMMPS binary. Exit 0 when done, 77 when LAMMPS is absent
(skipped), 2 on a bad option or a failed run.
EOF
}

die() { echo "anchor_ab.sh: $*" >&2; exit 2; }

here=$(cd "$(dirname "$0")" && pwd)
sizes=10000 pairs=3 cpu=1 timed=1 lwarm=2 skin=0.8 bench_args="" build=build/release logs="" niceness=10
need() { [ $# -ge 2 ] || die "$1 needs a value (see --help)"; }
while [ $# -gt 0 ]; do
  case $1 in
    -h|--help) usage; exit 0 ;;
    --sizes) need "$@"; sizes=$2; shift 2 ;;
    --pairs) need "$@"; pairs=$2; shift 2 ;;
    --cpu) need "$@"; cpu=$2; shift 2 ;;
    --timed) need "$@"; timed=$2; shift 2 ;;
    --lammps-warm) need "$@"; lwarm=$2; shift 2 ;;
    --skin) need "$@"; skin=$2; shift 2 ;;
    --bench-args) need "$@"; bench_args=$2; shift 2 ;;
    --build) need "$@"; build=$2; shift 2 ;;
    --logs) need "$@"; logs=$2; shift 2 ;;
    --nice) need "$@"; niceness=$2; shift 2 ;;
    *) die "unknown option '$1' (see --help)" ;;
  esac
done
case $pairs in ''|*[!0-9]*|0) die "--pairs $pairs: give an integer >= 1" ;; esac
case $cpu in ''|*[!0-9]*) die "--cpu $cpu: give a vCPU number" ;; esac
for x in "$timed" "$lwarm" "$skin"; do
  awk -v x="$x" 'BEGIN { exit !(x + 0 > 0 && x == x + 0) }' || die "'$x': --timed, --lammps-warm and --skin must be numbers > 0"
done
for n in $sizes; do
  case $n in ''|*[!0-9]*) die "--sizes: '$n' is not a grain count" ;; esac
done

LMP=${LMP:-lmp}
if ! command -v "$LMP" >/dev/null 2>&1; then
  echo "anchor_ab.sh: LAMMPS ('$LMP') not found; it is optional (Debian package lammps): skipped"
  exit 77
fi
bench=$build/tests/bench/bench_sim
[ -x "$bench" ] || die "$bench: not built (cmake --build --preset release --target bench_sim)"
command -v taskset >/dev/null 2>&1 || die "taskset not found (util-linux)"

if [ -n "$logs" ]; then
  mkdir -p "$logs" || die "--logs $logs: cannot create it"
else
  logs=$(mktemp -d)
  trap 'rm -rf "$logs"' EXIT
fi

# LAMMPS: one run; prints "cpu_s_per_strain p T".
run_lammps() { # N k
  side=$(awk -v n="$1" 'BEGIN { printf "%d", sqrt(n) + 0.5 }')
  log=$logs/lammps-$1-$2.log
  nice -n "$niceness" taskset -c "$cpu" "$LMP" -in "$here/lammps/shear2d.in" -log "$log" -screen none \
    -var side "$side" -var warm "$lwarm" -var timed "$timed" -var skin "$skin" >/dev/null 2>&1 ||
    die "LAMMPS failed (log $log)"
  awk '/^Loop time of/ { loop = $4 } /% CPU use with/ { sub("%", "", $1); pct = $1 }
       /^ANCHOR p / { p = $3; T = $7; strain = $11 * $13 }
       END { if (!strain || !loop) exit 1; printf "%.4f %.2f %.3f\n", loop * pct / 100 / strain, p, T }' "$log" ||
    die "no timed run in $log"
}

# grancorr: one bench_sim row; prints "cpu_s_per_strain p T steady warm sweeps".
run_grancorr() { # N k
  out=$logs/grancorr-$1-$2.txt
  # shellcheck disable=SC2086 # bench_args are words
  nice -n "$niceness" taskset -c "$cpu" "$bench" --sizes "$1" --timed-strain "$timed" $bench_args >"$out" 2>&1 ||
    die "bench_sim failed (output $out)"
  awk '/^ +N +tile/ { for (i = 1; i <= NF; ++i) col[$i] = i; head = 1; next }
       head && $1 ~ /^[0-9]+$/ {
         printf "%s %s %s %s %s %s\n", $col["cpu_s/strain"], $col["p"], $col["T"], $col["steady"], $col["warm"], $col["sw_mean"]
         found = 1; exit }
       END { if (!found) exit 1 }' "$out" || die "no timing row in $out"
}

echo "# anchor_ab.sh $(date -u '+%Y-%m-%d %H:%M UTC'), vCPU $cpu, load $(cut -d' ' -f1-3 /proc/loadavg), LAMMPS $("$LMP" -h 2>/dev/null | sed -n 's/^Large-scale Atomic.* Simulator - //p' | head -n 1)"
echo "# bench_sim --timed-strain $timed $bench_args; LAMMPS warm-up strain $lwarm, timed strain $timed, skin $skin"
echo "# CPU s per unit strain of the timed windows; ratio = grancorr / LAMMPS; grancorr p, T ± block errors"
printf '%8s %4s %6s %10s %10s %7s %9s %8s %14s %12s %6s %6s %7s\n' N pair order lammps_s grancorr_s ratio lammps_p lammps_T grancorr_p grancorr_T steady warm sweeps
for n in $sizes; do
  ratios=""
  k=1
  while [ "$k" -le "$pairs" ]; do
    if [ $((k % 2)) -eq 1 ]; then
      order=AB
      l=$(run_lammps "$n" "$k"); g=$(run_grancorr "$n" "$k")
    else
      order=BA
      g=$(run_grancorr "$n" "$k"); l=$(run_lammps "$n" "$k")
    fi
    # shellcheck disable=SC2086 # split the two runs' figures into fields
    set -- $l $g
    ratio=$(awk -v a="$4" -v b="$1" 'BEGIN { printf "%.3f", a / b }')
    ratios="$ratios $ratio"
    printf '%8s %4s %6s %10s %10s %7s %9s %8s %14s %12s %6s %6s %7s\n' "$n" "$k" "$order" "$1" "$4" "$ratio" "$2" "$3" "$5" "$6" "$7" "$8" "$9"
    k=$((k + 1))
  done
  echo "$ratios" | tr ' ' '\n' | sed '/^$/d' | sort -g | awk -v n="$n" '
    { r[NR] = $1 } END { m = NR % 2 ? r[(NR + 1) / 2] : (r[NR / 2] + r[NR / 2 + 1]) / 2
      printf "# N = %s: ratio grancorr/LAMMPS median %.3f, range %.3f-%.3f over %d pairs\n", n, m, r[1], r[NR], NR }'
done
