#!/usr/bin/env bash
# The test of scripts/reproduce.sh (registered in tests/scripts/CMakeLists.txt):
#   test_reproduce.sh SOURCE_DIR BUILD_DIR WORK_DIR
# Runs --tiny from scratch into WORK_DIR and checks what the page and its tables must hold; runs it
# again and checks that nothing is redone; checks that bad options and a template with an unknown
# placeholder fail. Exit 0 when every check passes, 1 with the failed check on stderr otherwise.
set -uo pipefail
src=$1 bin=$2 work=$3
script=$src/scripts/reproduce.sh
fails=0
check() {   # check DESCRIPTION COMMAND...: COMMAND must succeed
  local what=$1
  shift
  if "$@"; then echo "ok: $what"; else echo "FAILED: $what" >&2; fails=$((fails + 1)); fi
}

check "bash -n" bash -n "$script"
rm -rf "$work"
mkdir -p "$work"
bash "$script" --tiny --no-build --bin "$bin" --out "$work/out" --jobs 2 > "$work/first.txt" 2>&1
rc=$?
check "a --tiny run from scratch exits 0 (rc $rc; see $work/first.txt)" test "$rc" -eq 0
page=$work/out/docs/reproduction.md
check "the page is written into OUT/docs (not the source tree's docs/)" test -s "$page"
check "no placeholder is left on the page" bash -c "! grep -q '@[A-Za-z0-9_]*@' '$page'"
check "the page names the revision and the CPU time" \
  bash -c "grep -q 'revision \`[0-9a-f]\{7,\}' '$page' && grep -q 'CPU-minutes' '$page'"
check "the summary table has its ten rows" test "$(grep -c '^| .* | .* | .* | .* |$' "$page")" -ge 11
for t in figxi figxi_inset xielastic figmuxi forcedists_a forcedists_b fmaxclose nubce nuc; do
  f=$work/out/docs/reproduction/$t.csv
  check "$t.csv has a header and at least one row" test "$(wc -l < "$f" 2> /dev/null || echo 0)" -ge 2
done
# The tests of the differences: the f_max drop (default, dt x 0.5, dt x 2, N x 2) and friction at
# nu = 0.5 (seed 2 at mu = 0, 0.1, 0.5; e_t = 0.5 at mu = 0.1, 0.5; seed 1 from the main grid, which
# has mu = 0 only there in the tiny plan); theta0.csv may hold no run at this size.
check "fdrop.csv holds the four variants" \
  bash -c "cut -d, -f1 '$work/out/docs/reproduction/fdrop.csv' | sort -u | tr '\n' '|' | grep -q '^N x 2|default|dt x 0.5|dt x 2|variant|$'"
check "friction.csv holds the 6 runs at nu = 0.5" \
  test "$(($(wc -l < "$work/out/docs/reproduction/friction.csv") - 1))" -eq 6
check "theta0.csv has its header" grep -q '^table,nu,e,frames,dt,regime,xi_ratio,a0,theta0' "$work/out/docs/reproduction/theta0.csv"
# The tiny main grid has e = 0, 0.25, 0.75 at three nu: nine rows, each with a finite xi or NaN.
check "figxi.csv holds the nine runs of the main grid" test "$(($(wc -l < "$work/out/docs/reproduction/figxi.csv") - 1))" -eq 9
check "the inset holds dt factors 0.5, 1 and 2" \
  bash -c "cut -d, -f1 '$work/out/docs/reproduction/figxi_inset.csv' | sort -u | tr '\n' ' ' | grep -q '^0.5 1 2 dt_factor $'"
# Every image the page links exists and is a PNG of at most 1000 x 800 pixels.
while read -r png; do
  f=$work/out/docs/$png
  check "$png exists" test -s "$f"
  size=$(python3 -c "import struct,sys; d=open(sys.argv[1],'rb').read(24); print(*struct.unpack('>II', d[16:24]) if d[:8]==b'\x89PNG\r\n\x1a\n' else (0, 0))" "$f")
  read -r w h <<< "$size"
  check "$png is a PNG of at most 1000 x 800 ($w x $h)" test "$w" -gt 0 -a "$w" -le 1000 -a "$h" -le 800
done < <(grep -o '](reproduction/[^)]*\.png)' "$page" | sed 's/^](//; s/)$//')
check "the per-stage costs are recorded" test -s "$work/out/stages.tsv"

# A second run redoes no simulation and no analysis.
bash "$script" --tiny --no-build --bin "$bin" --out "$work/out" --jobs 2 > "$work/second.txt" 2>&1
rc=$?
check "the second run exits 0" test "$rc" -eq 0
check "the second run redoes no sweep, batch or forces stage" \
  bash -c "! grep -E '^reproduce: (sweep|batch|forces) .*done' '$work/second.txt'"
check "the second run says the sweeps are up to date" grep -q 'sweep main .*up to date' "$work/second.txt"

# A removed results table is remade, and only it.
rm "$work/out/tables/fmax.json"
bash "$script" --tiny --no-build --bin "$bin" --out "$work/out" --jobs 2 > "$work/third.txt" 2>&1
check "a removed table is remade" grep -q '^reproduce: batch fmax .*done' "$work/third.txt"
check "and nothing else is simulated" bash -c "! grep -E '^reproduce: sweep .*done' '$work/third.txt'"

# A run made with other parameters (here: another dt under the same name, as after a change of the
# default dt) is moved aside and redone, and its analysis with it.
d=$work/out/runs/dt-x2-nu0.7
cp "$work/out/runs/dt-x0.5-nu0.7/nu0.700_e0.00_mu0.00.h5" "$d/nu0.700_e0.00_mu0.00.h5"
rm "$d/.reproduce-args"
bash "$script" --tiny --no-build --bin "$bin" --out "$work/out" --jobs 2 > "$work/fourth.txt" 2>&1
rc=$?
check "a stale run does not stop the script (rc $rc)" test "$rc" -eq 0
check "the stale sweep is moved aside and redone" grep -q 'sweep dt-x2-nu0.7: its runs differ .* redoing' "$work/fourth.txt"
check "its batch is redone" grep -q '^reproduce: batch dt-x2-nu0.7 .*done' "$work/fourth.txt"
check "the redone run has its own dt again" bash -c "grep -q '^2,0.7,' '$work/out/docs/reproduction/figxi_inset.csv'"

# Bad options: exit 2, one line.
bash "$script" --bogus > "$work/bad.txt" 2>&1
rc=$?
check "an unknown option is exit 2" test "$rc" -eq 2
bash "$script" --tiny --jobs 0 > "$work/bad.txt" 2>&1
rc=$?
check "--jobs 0 is exit 2" test "$rc" -eq 2

# The placeholder check of the page step can fail: a template with an unknown name is refused.
printf 'x @NO_SUCH_VALUE@\n' > "$work/bad.md.in"
python3 "$src/scripts/reproduce/tables.py" page "$work/out" "$work/bad.md.in" "$work/bad.md" > "$work/bad.txt" 2>&1
rc=$?
check "a template with an unknown placeholder is refused" test "$rc" -ne 0 -a ! -e "$work/bad.md"

if ((fails)); then
  echo "test_reproduce: $fails checks failed" >&2
  exit 1
fi
echo "test_reproduce: all checks passed"
