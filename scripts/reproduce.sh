#!/usr/bin/env bash
# Remakes the seed paper's figures (Lois, Lemaitre & Carlson) with grancorr and writes
# docs/reproduction.md: each figure beside the paper's statement, paper value / ours / verdict.
#
#   scripts/reproduce.sh [--quick|--paper|--tiny] [--out DIR] [--jobs N] [--docs DIR] [--no-build]
#
#   --quick     small systems (1000 grains), a few states per figure (default; about 10 CPU-minutes,
#               the measured figure is on the page it writes)
#   --paper     the paper's sizes: 10^4 grains (100 x 100), 5000 recorded steps per state (not run
#               here: by extrapolation tens of CPU-hours; for a cluster or a long night, resumable)
#   --tiny      a seconds-long configuration for the test of this script (tests/scripts): every
#               stage runs, the numbers mean nothing; writes its page into OUT/docs by default
#   --out DIR   working directory: trajectories, results, tables, log (default out/reproduce,
#               out/reproduce-paper with --paper)
#   --jobs N    runs at once (default: the cores this process may use)
#   --docs DIR  where reproduction.md and reproduction/ go (default docs/, OUT/docs with --tiny)
#   --no-build  use the programs already in build/release (or --bin DIR) instead of building them
#   --bin DIR   the build directory holding sim/grancorr-sim and analyze/grancorr-analyze
#
# Resumable: rerunning after a kill redoes only what is missing. `grancorr-sim sweep` skips its
# finished runs and resumes interrupted ones; `batch` skips runs whose results are up to date; a
# table, CSV or figure is skipped when it exists and is newer than everything it is made from.
# One line per stage on stdout; everything else goes to OUT/reproduce.log. On failure: the stage,
# the log and its last lines, exit non-zero.
set -euo pipefail
cd "$(dirname "$0")/.."
root=$PWD

mode=quick out="" jobs="" docs="" build=1 bin=build/release
while (($#)); do
  case "$1" in
    --quick) mode=quick ;;
    --paper) mode=paper ;;
    --tiny) mode=tiny ;;
    --out) out=${2:?--out needs a directory}; shift ;;
    --jobs|-j) jobs=${2:?--jobs needs a number}; shift ;;
    --docs) docs=${2:?--docs needs a directory}; shift ;;
    --no-build) build=0 ;;
    --bin) bin=${2:?--bin needs a directory}; shift ;;
    -h|--help) sed -n 2,24p "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
    *) echo "reproduce: unknown option '$1' (see --help)" >&2; exit 2 ;;
  esac
  shift
done
[[ -n $jobs ]] || jobs=$(nproc)
[[ $jobs =~ ^[1-9][0-9]*$ ]] || { echo "reproduce: --jobs '$jobs': must be a positive integer" >&2; exit 2; }
case $mode in
  paper) out=${out:-out/reproduce-paper} ;;
  *) out=${out:-out/reproduce} ;;
esac
[[ -n $docs ]] || { if [[ $mode == tiny ]]; then docs=$out/docs; else docs=docs; fi; }
out=$(realpath -m "$out") docs=$(realpath -m "$docs") bin=$(realpath -m "$bin")

# --- the configuration of each mode -------------------------------------------------------------
# Recording: only what the analyses read (corr: force; forces: contacts and the pre-solve contact
# velocities; batch: observables). Positions are always written.
elements=force,contacts,contact_velocities,observables
e_list=0,0.25,0.5,0.75,0.9                    # figxi's restitutions (figcl: 0.25, kinetic pdf: 0.75)
delta_list="0 0.1 0.2 0.26 0.4 0.6"           # xielastic: half-widths Delta/sigma
case $mode in
  tiny)
    N=150 frames=20 every=5 warm=1 extra=""
    nu_main=0.5,0.7,0.78
    e_list=0,0.25,0.75
    nu_fmax=0.76,0.77
    nu_mu01=0.6,0.7 nu_mu05=0.6,0.7
    N_el=150 frames_el=100 every_el=10 nu_el=0.3
    delta_list="0 0.26"
    nu_dt=0.7 dt_factors="0.5 2"
    sel_cl=0.5,0.7,0.78 sel_angle=0.5,0.7,0.78 sel_pdf=0.5,0.7,0.78
    nu_angle=0.7,0.78 frames_angle=40
    nu_fdrop=0.77,0.78 nu_fdrop2=0.76,0.77 N_fdrop=300 nu_seed=0.5 seeds="2"
    boot=40 ;;
  quick)
    N=1000 frames=300 every=10 warm=10 extra=""
    nu_main=0.3,0.5,0.6,0.65,0.7,0.74,0.77,0.79,0.81
    nu_fmax=0.75,0.76,0.763,0.766,0.767,0.772,0.775,0.777,0.78,0.785   # 0.77: in the main grid
    # With friction xi outgrows the 1000-grain box (declined) from nu = 0.79 (mu = 0.1) and 0.74
    # (mu = 0.5), where the runs also cost most: the lists stop there.
    nu_mu01=0.5,0.6,0.7,0.74,0.77,0.79
    nu_mu05=0.5,0.6,0.65,0.7,0.74
    N_el=1000 frames_el=1000 every_el=5 nu_el=0.1
    nu_dt=0.6,0.7,0.74,0.77 dt_factors="0.5 2"
    sel_cl=0.6,0.77,0.81 sel_pdf=0.5,0.6,0.7,0.74,0.77,0.81   # e = 0, 0.81: declined
    # e0anglexi: at e = 0 and 300 frames the integral of C along the dilational axis is within its
    # noise at nu = 0.6-0.74 (aniso declines): these states again with a 4x longer window.
    nu_angle=0.6,0.65,0.7,0.74,0.77,0.79 frames_angle=1200 sel_angle=0.6,0.7,0.77,0.79
    # The differences' tests: the f_max drop at half the time step and at twice the grains; the
    # friction at nu = 0.5 with other seeds and another tangential restitution.
    nu_fdrop=0.77,0.775,0.78,0.785,0.79 nu_fdrop2=0.75,0.755,0.76,0.763,0.766,0.767,0.77,0.775,0.78 N_fdrop=2000
    nu_seed=0.5 seeds="2 3"
    boot=200 ;;
  paper)
    # 100 x 100 grains, 1000 frames every 5 steps = 5000 recorded steps per state (the paper's
    # average); float32 + gzip keep a run near 0.5 GB; checkpoints let a killed run continue.
    N=10000 frames=1000 every=5 warm=10 extra="--float32 --compression 4 --checkpoint-every 20000"
    nu_main=0.1,0.3,0.5,0.6,0.65,0.7,0.72,0.74,0.76,0.77,0.78,0.79,0.8,0.81,0.82,0.83
    nu_fmax=0.75,0.76,0.763,0.765,0.766,0.767,0.768,0.772,0.775,0.78   # 0.77: in the main grid
    nu_mu01=0.5,0.6,0.7,0.74,0.76,0.78,0.8,0.81,0.82
    nu_mu05=0.5,0.6,0.7,0.74,0.76,0.77,0.78
    N_el=10000 frames_el=5000 every_el=2 nu_el=0.1
    nu_dt=0.6,0.7,0.77,0.81 dt_factors="0.25 0.5 2"
    sel_cl=0.6,0.77,0.81 sel_pdf=0.5,0.6,0.7,0.74,0.77,0.81
    nu_angle=0.6,0.7,0.77,0.81 frames_angle=4000 sel_angle=0.6,0.7,0.77,0.81
    nu_fdrop=0.76,0.765,0.77,0.775,0.78 nu_fdrop2=0.75,0.76,0.765,0.77 N_fdrop=20000 nu_seed=0.5 seeds="2 3"
    boot=400 ;;
esac

sim=$bin/sim/grancorr-sim
ana=$bin/analyze/grancorr-analyze
py=(python3 "$root/scripts/reproduce/tables.py")
mkdir -p "$out" "$docs/reproduction"
log=$out/reproduce.log
stages=$out/stages.tsv        # stage, seconds, CPU seconds, date: one line per stage run, all invocations
[[ -f $stages ]] || : > "$stages"
printf '\n##### %s reproduce.sh --%s --out %s (pid %d)\n' "$(date -u +%FT%TZ)" "$mode" "$out" $$ >> "$log"
start=$SECONDS

cpu_children() {   # CPU seconds (user + sys) of this shell's finished children so far
  sed -n 2p "$out/.times" | awk '{ s = 0; for (i = 1; i <= 2; i++) { split($i, a, "m"); s += a[1] * 60 + a[2] } printf "%.2f", s }'
}

# stage NAME COMMAND...: runs COMMAND with its output appended to the log; prints one line.
stage() {
  local name=$1 t0=$SECONDS c0 c1 rc=0
  shift
  printf 'reproduce: %-38s' "$name"
  printf '\n=== %s: %s\n' "$name" "$*" >> "$log"
  times > "$out/.times"    # in this shell: a $(...) subshell would count only its own children
  c0=$(cpu_children)
  "$@" >> "$log" 2>&1 || rc=$?
  times > "$out/.times"
  c1=$(cpu_children)
  local note=""
  if ((rc == 1 && ${soft:-0})); then
    note="  (some runs failed: see their rows in the table and the log)"
    rc=0
  fi
  if ((rc != 0 && rc == ${tolerate:--1})); then
    printf 'refused (exit %d)\n' "$rc"
    return "$rc"
  fi
  if ((rc != 0)); then
    printf 'FAILED (exit %d)\n' "$rc"
    printf 'reproduce: stage "%s" failed; full log: %s. Its last lines:\n' "$name" "$log" >&2
    tail -n 15 "$log" | sed 's/^/  | /' >&2
    exit "$rc"
  fi
  local cpu
  cpu=$(awk -v a="$c0" -v b="$c1" 'BEGIN { printf "%.1f", b - a }')
  printf '%s\t%d\t%s\t%s\n' "$name" $((SECONDS - t0)) "$cpu" "$(date -u +%FT%TZ)" >> "$stages"
  printf 'done (%4d s, %6.1f CPU s)%s\n' $((SECONDS - t0)) "$cpu" "$note"
}
skip() { printf 'reproduce: %-38sup to date\n' "$1"; }

# fresh OUTPUT INPUT...: OUTPUT exists and is newer than every INPUT (files or directories' files).
fresh() {
  local target=$1 f
  shift
  [[ -e $target ]] || return 1
  for f in "$@"; do
    if [[ -d $f ]]; then
      [[ -z $(find "$f" -newer "$target" -type f -print -quit) ]] || return 1
    else
      [[ -e $f && ! $f -nt $target ]] || return 1
    fi
  done
}

# --- build --------------------------------------------------------------------------------------
if ((build)); then
  # On a fresh machine: the compiler, the libraries and python3 (tables.py), only what is missing.
  stage install bash "$root/scripts/install-deps.sh"
  stage configure cmake --preset release
  stage build cmake --build --preset release -j "$jobs" --target grancorr-sim grancorr-analyze
fi
[[ -x $sim && -x $ana ]] || { echo "reproduce: $sim or $ana missing (build them or drop --no-build)" >&2; exit 2; }
sim_version=$("$sim" --version | tr '\n' ' ')   # a new build re-checks every sweep (sweep itself skips what is done)
have_figure=0
# (the help is captured first: grep -q closing the pipe early would fail the pipeline under pipefail)
help=$("$ana" --help 2>/dev/null || true)
grep -q '^ *figure ' <<< "$help" && have_figure=1
have_timeavg=0
help=$("$ana" corr --help 2>/dev/null || true)
grep -q -- '--time-average' <<< "$help" && have_timeavg=1
# C normalised per frame, then averaged over frames (the paper: "the average value of C(l) over at
# least 5000 time steps"), named explicitly when this build can also pool; the pooled variant beside.
corr_default=""
((have_timeavg)) && corr_default="--time-average per-frame"

common=(-N "$N" --warmup-strain "$warm" --record-every "$every" --frames "$frames" --elements "$elements" -j "$jobs" -q)
# shellcheck disable=SC2206
common+=($extra)
boots="--bootstrap $boot"
runs=$out/runs res=$out/res tab=$out/tables
mkdir -p "$runs" "$res" "$tab"
: > "$out/sweeps.txt"    # this invocation's sweeps, for the page (an earlier plan's may lie beside them)

# sweep NAME ARGS...: one grancorr-sim sweep into OUT/runs/NAME (it resumes by itself).
sweep() {
  local name=$1
  shift
  echo "$name" >> "$out/sweeps.txt"
  if [[ -f $runs/$name/sweep.json ]] && ! grep -q '"status": *"\(pending\|failed\)"' "$runs/$name/sweep.json" \
      && [[ -f $runs/$name/.reproduce-args ]] && [[ "$(cat "$runs/$name/.reproduce-args")" == "$* ${common[*]}"$'\n'"$sim_version" ]]; then
    skip "sweep $name"
    return
  fi
  local rc=0
  tolerate=2 stage "sweep $name" "$sim" sweep "$@" "${common[@]}" --out "$runs/$name" || rc=$?
  if ((rc == 2)) && tail -n 3 "$log" | grep -q 'remove it or use another --out'; then
    # Runs made with other parameters than this build resolves (e.g. an older default dt): keep
    # them aside, redo the sweep; batch then redoes their analyses (their inputs changed).
    local aside
    aside=$runs/$name.stale-$(date -u +%Y%m%dT%H%M%S)
    mv "$runs/$name" "$aside"
    printf 'reproduce: sweep %s: its runs differ from what this build makes; moved to %s, redoing\n' "$name" "$aside"
    stage "sweep $name" "$sim" sweep "$@" "${common[@]}" --out "$runs/$name"
  elif ((rc != 0)); then
    printf 'reproduce: stage "sweep %s" failed; full log: %s. Its last lines:\n' "$name" "$log" >&2
    tail -n 15 "$log" | sed 's/^/  | /' >&2
    exit "$rc"
  fi
  printf '%s\n%s' "$* ${common[*]}" "$sim_version" > "$runs/$name/.reproduce-args"
}

# [xi_args=...] [corr_args=...] batch NAME MANIFEST [BATCH OPTIONS...]: the analyses of a sweep into OUT/res/NAME and the table
# OUT/tables/NAME.{h5,csv,json}; skipped when the table is newer than the manifest and every run.
batch() {
  local name=$1 manifest=$2
  shift 2
  local inputs=("$manifest") a
  if [[ $manifest == *.json ]]; then
    inputs+=("$(dirname "$manifest")"/nu*.h5)
  else
    mapfile -t -O 1 inputs < "$manifest"
  fi
  for a in "$@"; do [[ -f $a ]] && inputs+=("$a"); done   # e.g. the --xi-el reference
  local cmd=("$ana" batch --manifest "$manifest" --results-dir "$res/$name" -o "$tab/$name.h5" -q
    --xi-args "${xi_args:-$boots}" --aniso-args "$boots" --forces-args "$boots" "$@")
  local ca=${corr_args:-$corr_default}
  [[ -z $ca ]] || cmd+=(--corr-args "$ca")
  # The table is up to date when it is newer than its inputs and was made by the same command.
  if fresh "$tab/$name.json" "${inputs[@]}" && [[ "$(cat "$tab/$name.cmd" 2> /dev/null)" == "${cmd[*]}" ]]; then
    skip "batch $name"
    return
  fi
  soft=1 stage "batch $name" "${cmd[@]}" -j "$jobs"
  printf '%s' "${cmd[*]}" > "$tab/$name.cmd"
}

# --- simulations and analyses, figure by figure ---------------------------------------------------
# xielastic first: its Delta = 0.26 sigma run is the measured xi_el of every other table.
el_runs=()
for d in $delta_list; do
  name=$(printf 'delta%.3f' "$d")
  hw=$(awk -v d="$d" 'BEGIN { printf "%.6g", d * 1.4 }')     # the option is a length: Delta/sigma x 1.4
  c_el=(-N "$N_el" --warmup-strain "$warm" --record-every "$every_el" --frames "$frames_el" --elements "$elements" -j "$jobs" -q)
  # shellcheck disable=SC2206
  c_el+=($extra)
  saved=("${common[@]}")
  common=("${c_el[@]}")
  sweep "$name" --nu "$nu_el" --e 0.9 --diameter-halfwidth "$hw"
  common=("${saved[@]}")
  el_runs+=("$name")
  batch "$name-eq2" "$runs/$name/sweep.json" --analyses corr,xi
  # C_pair is not weighted by the pair density, so its noisy tail dominates both integrals of Eq. 3
  # over the whole box: it is integrated up to 2 sigma, beyond every contact distance (sigma + Delta).
  xi_args="$boots --normalisation pair --lmax 2.8" batch "$name-pair" "$runs/$name/sweep.json" --analyses corr,xi
  if ((have_timeavg)); then
    corr_args="--time-average pooled" batch "$name-pooled" "$runs/$name/sweep.json" --analyses corr,xi
    corr_args="--time-average pooled" xi_args="$boots --normalisation pair --lmax 2.8" \
      batch "$name-pooled-pair" "$runs/$name/sweep.json" --analyses corr,xi
  fi
done
# The reference exists only when the dilute run had contacts and its analysis succeeded; without
# it, batch's default xi_el (1.013 sigma, docs/analyses/batch.md) is used and the page says so.
ref_of() {
  local f
  f=$(ls "$res/$1/"*.results.h5 2> /dev/null | head -n 1)
  if [[ -n $f && -s $f ]]; then echo "--xi-el $f"; fi
}
# shellcheck disable=SC2207
xi_ref=($(ref_of delta0.260-eq2))
((${#xi_ref[@]})) || echo "reproduce: no measured xi_el (the dilute Delta = 0.26 sigma run has none): batch's default is used"

sweep main --nu "$nu_main" --e "$e_list"
batch main "$runs/main/sweep.json" "${xi_ref[@]}"
sweep fmax --nu "$nu_fmax" --e 0.75
batch fmax "$runs/fmax/sweep.json" "${xi_ref[@]}"
sweep mu0.1 --nu "$nu_mu01" --e 0 --mu 0.1
batch mu0.1 "$runs/mu0.1/sweep.json" "${xi_ref[@]}"
sweep mu0.5 --nu "$nu_mu05" --e 0 --mu 0.5
batch mu0.5 "$runs/mu0.5/sweep.json" "${xi_ref[@]}"
# --- tests of the differences the page explains (sweeps with their own sizes) ---------------------
# with_common OPTIONS... -- COMMAND...: COMMAND with the sweep options of `common` replaced by OPTIONS
# (the rest as in common).
with_common() {
  local saved=("${common[@]}") o=()
  while [[ $1 != -- ]]; do o+=("$1"); shift; done
  shift
  common=("${o[@]}" --elements "$elements" -j "$jobs" -q)
  # shellcheck disable=SC2206
  common+=($extra)
  "$@"
  common=("${saved[@]}")
}
# e0anglexi and theta0: e = 0 with a longer window (theta0 against the window, too).
with_common -N "$N" --warmup-strain "$warm" --record-every "$every" --frames "$frames_angle" -- \
  sweep angle --nu "$nu_angle" --e 0
batch angle "$runs/angle/sweep.json" "${xi_ref[@]}"
# The f_max drop at e = 0.75: at half the default time step of these states, and with twice the grains.
# (the default dt is the same at every nu of the list, all below 0.8: docs/physics.md)
dt_half=$("${py[@]}" dt-of "$tab/fmax.json" 0.75 "${nu_fmax%%,*}" 0.5)
sweep fdrop-dt0.5 --nu "$nu_fdrop" --e 0.75 --dt "$dt_half"
batch fdrop-dt0.5 "$runs/fdrop-dt0.5/sweep.json" "${xi_ref[@]}"
# Half the step moves the drop up in nu (measured): twice the step, over the paper's range.
dt_twice=$("${py[@]}" dt-of "$tab/fmax.json" 0.75 "${nu_fmax%%,*}" 2)
sweep fdrop-dt2 --nu "$nu_fdrop2" --e 0.75 --dt "$dt_twice"
batch fdrop-dt2 "$runs/fdrop-dt2/sweep.json" "${xi_ref[@]}"
with_common -N "$N_fdrop" --warmup-strain "$warm" --record-every "$every" --frames "$frames" -- \
  sweep fdrop-N --nu "$nu_fdrop" --e 0.75
batch fdrop-N "$runs/fdrop-N/sweep.json" "${xi_ref[@]}"
# Friction at moderate nu: the same three mu from other initial states, and mu > 0 with e_t = 0.5.
for s in $seeds; do
  sweep "seed$s" --nu "$nu_seed" --e 0 --mu 0,0.1,0.5 --seed "$s"
  batch "seed$s" "$runs/seed$s/sweep.json" "${xi_ref[@]}"
done
sweep et0.5 --nu "$nu_seed" --e 0 --mu 0.1,0.5 --restitution-tangential 0.5
batch et0.5 "$runs/et0.5/sweep.json" "${xi_ref[@]}"

if ((have_timeavg)); then
  # The same runs with the pooled normalisation over time (and its own pooled xi_el): does it move
  # the xi/xi_el at which P(f) loses its peak?
  # shellcheck disable=SC2207
  xi_ref_pooled=($(ref_of delta0.260-pooled))
  corr_args="--time-average pooled" batch main-pooled "$runs/main/sweep.json" --analyses corr,xi "${xi_ref_pooled[@]}"
  corr_args="--time-average pooled" batch fmax-pooled "$runs/fmax/sweep.json" --analyses corr,xi "${xi_ref_pooled[@]}"
fi

# figxi inset: e = 0 at multiples of the default time step of each state (read from the main table).
# OUT/dt-tables.txt names this plan's tables (tables of an earlier plan may lie beside them).
: > "$out/dt-tables.txt"
while read -r factor nu dt; do
  name=$(printf 'dt-x%s-nu%s' "$factor" "$nu")
  sweep "$name" --nu "$nu" --e 0 --dt "$dt"
  batch "$name" "$runs/$name/sweep.json" "${xi_ref[@]}"
  echo "$name" >> "$out/dt-tables.txt"
done < <("${py[@]}" dt-plan "$tab/main.json" "$nu_dt" $dt_factors)

# forcedists: P(f) of single runs as CSV (forces --csv), for the offset curves.
pdf_dir=$out/pdf
mkdir -p "$pdf_dir"
while read -r table run; do
  stem=$(basename "$run" .h5)
  if fresh "$pdf_dir/$table/$stem/kde.csv" "$run"; then continue; fi
  stage "forces $table/$stem" "$ana" forces "$run" --csv "$pdf_dir/$table/$stem" --bootstrap 0
done < <("${py[@]}" pdf-runs "$tab/main.json")

# --- tables and figures ---------------------------------------------------------------------------
fig=$docs/reproduction
stage tables "${py[@]}" csv "$out" "$fig"

plotdir=$out/plots
if fresh "$plotdir/main/batch_xi_nu.png" "$tab/main.h5" "$ana"; then
  skip "plot main"
else
  rm -rf "$plotdir/main"
  stage "plot main" "$ana" plot "$tab/main.h5" --out "$plotdir/main"
fi
for p in batch_nu_bc:nubce batch_state_diagram:phasediagram batch_xi_nu:figxi_plot batch_fmax_nu:fmax_nu; do
  if [[ -f $plotdir/main/${p%%:*}.png ]]; then cp -p "$plotdir/main/${p%%:*}.png" "$fig/${p#*:}.png"; fi
done

# figure NAME ARGS...: one `grancorr-analyze figure` (when this build has it) to FIG/NAME.png.
figure() {
  local name=$1
  shift
  if ((!have_figure)); then
    printf 'reproduce: %-38sskipped (this grancorr-analyze has no "figure" subcommand)\n' "figure $name"
    return
  fi
  local inputs=() a
  for a in "$@"; do [[ -f $a ]] && inputs+=("$a"); done
  if ((${#inputs[@]} == 0)); then
    printf 'reproduce: %-38sskipped (no run of this figure in the tables)\n' "figure $name"
    return
  fi
  mkdir -p "$out/figure-cmds"
  if fresh "$fig/$name.png" "${inputs[@]}" "$ana" && [[ "$(cat "$out/figure-cmds/$name" 2> /dev/null)" == "$*" ]]; then
    skip "figure $name"
    return
  fi
  # A figure the data cannot give (e.g. no run with an applicable /aniso) is left out, not fatal:
  # the page then says it was not drawn.
  if tolerate=2 stage "figure $name" "$ana" figure "$@" -o "$fig/$name.png"; then
    printf '%s' "$*" > "$out/figure-cmds/$name"
  else
    rm -f "$fig/$name.png" "$out/figure-cmds/$name"
  fi
}
sel() { "${py[@]}" select "$out" "$@"; }   # results files of chosen runs (tables.py select)
xe=$("${py[@]}" xi-el-sigma "$out")          # the measured xi_el/sigma, nan without the reference
xe_line=() xe_pdf=()
if [[ $xe != nan ]]; then xe_line=(--hline "$xe"); xe_pdf=(--xi-el "$xe"); fi
mapfile -t r < <(sel main "e=0.25" "nu=$sel_cl")
figure figcl cl "${r[@]}" --label nu --title "C(ℓ), e = 0.25"
figure figcl_log cl "${r[@]}" --label nu --log --title "|C(ℓ)|, e = 0.25 (log axis)"
figure figxi xy "$fig/figxi.csv" --x nu --y xi_over_sigma --yerr xi_over_sigma_err --group e --log-y \
  --vline 0.845 --xlabel "ν" --ylabel "ξ/σ" "${xe_line[@]}"
figure figxi_inset xy "$fig/figxi_inset.csv" --x nu --y xi_over_sigma --yerr xi_over_sigma_err --group dt_factor \
  --log-y --xlabel "ν" --ylabel "ξ/σ (e = 0)"
figure xielastic xy "$fig/xielastic.csv" --x delta_over_sigma --y xi_el_over_sigma --yerr xi_el_over_sigma_err \
  --group definition --vline 0.26 --hline 0.785 --xlabel "Δ/σ" --ylabel "ξ#del#u/σ"
figure figmuxi xy "$fig/figmuxi.csv" --x nu --y xi_over_sigma --yerr xi_over_sigma_err --group mu --log-y \
  --xlabel "ν" --ylabel "ξ/σ (e = 0)"
mapfile -t r < <(sel angle "e=0" "nu=$sel_angle" "a0=finite")
figure e0anglexi xi-theta "${r[@]}" --label nu --title "ξ(θ), e = 0"
mapfile -t r < <(sel main "regime=network" "a0=finite" "limit=6")
figure anglexicollapse xi-theta "${r[@]}" --collapse --title "ξ(θ)/⟨ξ⟩, the 6 best-measured network-regime runs"
mapfile -t r < <(sel main "e=0.75" "nu=$sel_pdf")
figure figkineticpdf pdf --width 1000 --height 640 "${r[@]}" "${xe_pdf[@]}" --title "P(f) and P(f_bc), e = 0.75"
figure forcedists_a xy "$fig/forcedists_a.csv" --x f --y p_offset --group run --log-y --xlabel "f = F#dn#u/⟨F#dn#u⟩" \
  --ylabel "P(f), offset by decades"
figure forcedists_b xy "$fig/forcedists_b.csv" --x f --y p_offset --group run --log-y --xlabel "f = F#dn#u/⟨F#dn#u⟩" \
  --ylabel "P(f), offset by decades"
figure phasediagram_nuc xy "$fig/nubce.csv" --x nu_bc --y e --vline 0.845 --xlabel "ν#dbc#u (line: the paper's ν#dc#u)" \
  --ylabel "e" --title "ν#dbc#u(e) and the paper's ν#dc#u = 0.845"
figure fmaxclose xy "$fig/fmaxclose.csv" --x nu --y f_max --yerr f_max_err --vline 0.7665 --xlabel "ν (dotted: the paper's drop)" \
  --ylabel "f#dmax#u (e = 0.75)" --title "f#dmax#u against ν at e = 0.75"

# --- the page --------------------------------------------------------------------------------------
total=$(awk -F'\t' '{ s += $3 } END { printf "%.0f", s }' "$stages")   # every invocation's stages
stage page "${py[@]}" page "$out" "$root/scripts/reproduce/reproduction.md.in" "$docs/reproduction.md" \
  --mode "$mode" --cpu "$total" --jobs "$jobs" --have-figure "$have_figure" --have-timeavg "$have_timeavg"
echo "reproduce: finished in $((SECONDS - start)) s (CPU of the stages of all invocations: $total s):" \
  "$docs/reproduction.md, figures and tables in $fig/, log $log"
