#!/usr/bin/env bash
# same-bits.sh OLD_SIM NEW_SIM [WORKDIR]: runs four whole-run scenes with two grancorr-sim binaries
# and compares their outputs with h5diff; exits 0 only when every scene is identical.
#
# Why: a change meant to move or rename code (not to change the physics) must leave every
# trajectory the same to the bit; four scenes cover the solver's paths (frictionless packed
# sweeps, Coulomb sweeps, the two-thread team, the compliant law near jamming).
#   a  frictionless, 2500 grains, nu = 0.8 (the default scene)
#   b  mu = 0.3 (2500 grains, nu = 0.8)
#   c  --threads 2 (the default scene)
#   d  compliant (--compliance 0.01), nu = 0.84, 600 grains (seed 2: packing to 0.84 takes
#      minutes at 2500 grains, and fails for some seeds at a few hundred)
#
# Compared: every dataset and attribute of /particles, /contacts and /observables (h5diff, exact),
# and every attribute of the file (h5dump -A) except what must differ: the source revision
# (/parameters grancorr_revision and /h5md/creator version, "0.1.0 (<revision>)"), replaced by
# REV before the text diff, and the string sizes (STRSIZE lines, which follow from a revision's
# length, e.g. a "-dirty" suffix). Both binaries are run through the same symlink name and output
# name, so that /parameters command_line is the same.
set -euo pipefail

if [[ $# -lt 2 || $# -gt 3 ]]; then
  echo "usage: $0 OLD_SIM NEW_SIM [WORKDIR]" >&2
  exit 2
fi
old=$(realpath "$1")
new=$(realpath "$2")
work=${3:-$(mktemp -d /tmp/same-bits.XXXXXX)}
mkdir -p "$work"
work=$(realpath "$work")
for b in "$old" "$new"; do
  [[ -x $b ]] || { echo "$0: $b is not an executable" >&2; exit 2; }
done

declare -A scene=(
  [a]="--warmup-strain 0.2 --record-every 5 --frames 100"
  [b]="--friction 0.3 --warmup-strain 0.04 --record-every 2 --frames 50"
  [c]="--threads 2 --warmup-strain 0.2 --record-every 5 --frames 100"
  [d]="-N 600 --seed 2 --packing-fraction 0.84 --compliance 0.01 --warmup-strain 0.02 --record-every 2 --frames 50"
)

# run TAG BINARY SCENE: in WORKDIR/SCENE/TAG, through the symlink WORKDIR/bin/grancorr-sim.
run() {
  local tag=$1 bin=$2 s=$3
  mkdir -p "$work/$s/$tag" "$work/bin"
  ln -sfn "$bin" "$work/bin/grancorr-sim"
  # shellcheck disable=SC2086
  (cd "$work/$s/$tag" && "$work/bin/grancorr-sim" run -o out.h5 -q ${scene[$s]} >log.txt 2>&1) ||
    { echo "scene $s: $tag binary failed (see $work/$s/$tag/log.txt)" >&2; return 1; }
}

attributes() {  # the file's attributes as text, revisions and string sizes normalised
  h5dump -A "$1" | sed -E -e 's/[0-9a-f]{12}(-dirty)?/REV/g' -e '/STRSIZE/d' -e '1d'
}

status=0
for s in a b c d; do
  start=$SECONDS
  run old "$old" "$s"
  run new "$new" "$s"
  A=$work/$s/old/out.h5 B=$work/$s/new/out.h5
  same=yes
  for group in /particles /contacts /observables; do
    if ! h5diff -q "$A" "$B" "$group" "$group" >/dev/null 2>&1; then
      same=no
      echo "scene $s: $group differs:" >&2
      h5diff -r "$A" "$B" "$group" "$group" 2>&1 | head -20 >&2 || true
    fi
  done
  if ! diff <(attributes "$A") <(attributes "$B") >"$work/$s/attributes.diff"; then
    same=no
    echo "scene $s: attributes differ beyond the revision ($work/$s/attributes.diff):" >&2
    head -20 "$work/$s/attributes.diff" >&2
  fi
  frames=$(h5dump -H -d /observables/temperature/value "$A" | sed -nE 's/.*SIMPLE \{ \( ([0-9]+) \).*/\1/p' || true)
  echo "scene $s (${scene[$s]}): $([[ $same == yes ]] && echo identical || echo DIFFERENT)," \
       "${frames:-?} frames, $((SECONDS - start)) s"
  [[ $same == yes ]] || status=1
done
[[ $status == 0 ]] && echo "same bits: all four scenes identical" || echo "same bits: DIFFERENCES FOUND"
exit $status
