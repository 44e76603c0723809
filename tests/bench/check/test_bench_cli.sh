#!/bin/sh
# The bench programs' command lines and bench_sim's steady-state timing table, on tiny runs:
# --help (exit 0, usage), bad options (exit 2, one line), the warm-up rule's two outcomes, the
# table's columns, --sim-option, and anchor_ab.sh's skip without LAMMPS and its arithmetic on a
# stand-in LAMMPS with a known answer. Usage: test_bench_cli.sh SOURCE_DIR BUILD_DIR WORK_DIR
set -u
src=$1 build=$2 work=$3
bench=$build/tests/bench/bench_sim
anchor=$src/tests/bench/anchor_ab.sh
mkdir -p "$work"
fails=0
fail() { echo "FAIL: $*"; fails=$((fails + 1)); }

# --help: exit 0 and the usage naming the timing options.
out=$("$bench" --help 2>&1); rc=$?
[ $rc -eq 0 ] || fail "bench_sim --help: exit $rc"
for o in --sizes --states --timed-strain --min-warmup-strain --plateau-window --plateau-z --max-warmup-strain --sim-option; do
  echo "$out" | grep -q -- "$o" || fail "bench_sim --help does not explain $o"
done
out=$(sh "$anchor" --help 2>&1); rc=$?
[ $rc -eq 0 ] || fail "anchor_ab.sh --help: exit $rc"
echo "$out" | grep -q "^Usage: tests/bench/anchor_ab.sh" || fail "anchor_ab.sh --help: no usage"
for o in --sizes --pairs --cpu --timed --lammps-warm --skin --bench-args --build --logs; do
  echo "$out" | grep -q -- "$o" || fail "anchor_ab.sh --help does not explain $o"
done

# Bad input: exit 2 and one line naming the option.
out=$("$bench" --sizes 300 --sim-option nokey 2>&1); rc=$?
[ $rc -eq 2 ] || fail "bench_sim --sim-option nokey: exit $rc"
echo "$out" | tail -n 1 | grep -q -- "--sim-option nokey" || fail "bench_sim --sim-option nokey: '$out'"
out=$("$bench" --sizes 300 --sim-option solver.colour=red 2>&1); rc=$?
[ $rc -eq 2 ] || fail "bench_sim --sim-option solver.colour=red: exit $rc"
echo "$out" | tail -n 1 | grep -q "unknown key 'solver.colour'" || fail "unknown scene key not named: '$out'"
out=$("$bench" --sizes 300 --states 0.8:0.5 2>&1); rc=$?
[ $rc -eq 2 ] || fail "bench_sim --states 0.8:0.5: exit $rc"
out=$(sh "$anchor" --pairs 0 2>&1); rc=$?
[ $rc -eq 2 ] || fail "anchor_ab.sh --pairs 0: exit $rc ($out)"

# The value of column $2 in the first data row of table file $1.
column() {
  awk -v c="$2" '/^ +N +tile/ { for (i = 1; i <= NF; ++i) col[$i] = i; head = 1; next }
                 head && $1 ~ /^[0-9]+$/ { print $col[c]; exit }' "$1"
}

# A tiny steady-state row (300 grains, ~1 CPU s): every column of the issue's table is there.
tiny="--sizes 300 --min-warmup-strain 0.2 --plateau-window 0.1 --timed-strain 0.1"
# shellcheck disable=SC2086
"$bench" $tiny --sim-option solver.max_iterations=500 >"$work/tiny.txt" 2>&1 || fail "bench_sim tiny run: exit $?"
for c in N warm steady timed sw_mean sw_max cpu_us/gr-st cpu_s/strain T p; do
  v=$(column "$work/tiny.txt" "$c")
  [ -n "$v" ] || fail "tiny run: no column $c"
done
[ "$(column "$work/tiny.txt" N)" = 300 ] || fail "tiny run: N is not 300"
# A dense flow (nu = 0.8): sweeps per step >= 1, max >= mean, p > 0, positive CPU figures, and the
# strain per unit strain consistent: cpu_s/strain = cpu_us/gr-st * N / dt / 1e6 (dt = 1e-3 here),
# within the 3 printed digits of each (relative 1 %).
awk -v f="$(column "$work/tiny.txt" sw_mean)" -v m="$(column "$work/tiny.txt" sw_max)" \
    -v u="$(column "$work/tiny.txt" cpu_us/gr-st)" -v s="$(column "$work/tiny.txt" cpu_s/strain)" \
    -v p="$(column "$work/tiny.txt" p)" -v dt="$(column "$work/tiny.txt" dt)" 'BEGIN {
  split(p, pp, "±"); x = u * 300 / dt / 1e6
  exit !(f >= 1 && m >= f && pp[1] > 0 && u > 0 && s > 0 && (x - s) <= 0.01 * s && (s - x) <= 0.01 * s) }' ||
  fail "tiny run: inconsistent figures: $(tail -n 1 "$work/tiny.txt")"
grep -q -- "--sim-option solver.max_iterations=500" "$work/tiny.txt" || fail "tiny run: --sim-option not in the header"

# The warm-up rule's two outcomes. z = 1e-9: two windows' p never agree, so the warm-up runs to
# --max-warmup-strain (0.5 = 0.2 + 3 windows of 0.1) and the row says steady = no. A huge z: the
# first comparison agrees, the warm-up is 0.2 + 2 windows = 0.4 and steady = yes.
# shellcheck disable=SC2086
"$bench" $tiny --plateau-z 1e-9 --max-warmup-strain 0.5 >"$work/never.txt" 2>&1 || fail "bench_sim z=1e-9: exit $?"
[ "$(column "$work/never.txt" steady)" = no ] || fail "z = 1e-9: steady is not 'no'"
[ "$(column "$work/never.txt" warm)" = 0.50 ] || fail "z = 1e-9: warm-up $(column "$work/never.txt" warm), not 0.50"
# shellcheck disable=SC2086
"$bench" $tiny --plateau-z 1e9 >"$work/always.txt" 2>&1 || fail "bench_sim z=1e9: exit $?"
[ "$(column "$work/always.txt" steady)" = yes ] || fail "z = 1e9: steady is not 'yes'"
[ "$(column "$work/always.txt" warm)" = 0.40 ] || fail "z = 1e9: warm-up $(column "$work/always.txt" warm), not 0.40"

# anchor_ab.sh without LAMMPS: a message and exit 77 (ctest: skipped), nothing run.
out=$(LMP=/nonexistent/lmp sh "$anchor" --build "$build" 2>&1); rc=$?
[ $rc -eq 77 ] || fail "anchor_ab.sh without LAMMPS: exit $rc"
echo "$out" | grep -q "not found.*skipped" || fail "anchor_ab.sh without LAMMPS: '$out'"

# anchor_ab.sh on a stand-in LAMMPS (2.0 CPU s per unit strain, p 123, T 3.1) and a real tiny
# bench_sim row: one pair, its LAMMPS figure read from the last run, ratio = grancorr / 2.0.
if command -v taskset >/dev/null 2>&1 && taskset -c 0 true 2>/dev/null; then
  out=$(LMP="$src/tests/bench/check/fake_lmp.sh" sh "$anchor" --build "$build" --sizes 324 --pairs 1 --cpu 0 \
        --timed 0.1 --bench-args "--min-warmup-strain 0.1 --plateau-window 0.1" --logs "$work/anchor" 2>&1); rc=$?
  [ $rc -eq 0 ] || fail "anchor_ab.sh on the stand-in: exit $rc: $out"
  row=$(echo "$out" | awk '$1 == 324')
  # shellcheck disable=SC2086 # the row's fields
  set -- $row
  [ "${4:-}" = 2.0000 ] || fail "anchor_ab.sh: LAMMPS CPU s per strain '${4:-}', not 2.0000 (4.0 s x 50 % / strain 1)"
  if [ "${7:-}" != 123.00 ] || [ "${8:-}" != 3.100 ]; then fail "anchor_ab.sh: LAMMPS p, T '${7:-} ${8:-}'"; fi
  g=$(column "$work/anchor/grancorr-324-1.txt" cpu_s/strain)
  # The ratio is printed to 3 decimals: within half a unit of the last (plus float slack) of g/2.
  awk -v g="$g" -v s="${5:-}" -v r="${6:-}" 'BEGIN { exit !(s == g && (r - g / 2) <= 0.00051 && (g / 2 - r) <= 0.00051) }' ||
    fail "anchor_ab.sh: grancorr '${5:-}' (bench_sim said $g), ratio '${6:-}'"
  echo "$out" | grep -q "ratio grancorr/LAMMPS median" || fail "anchor_ab.sh: no summary line"
else
  echo "taskset unavailable: anchor_ab.sh's run not tested"
fi

[ $fails -eq 0 ] && echo "all checks passed"
exit $((fails > 0))
