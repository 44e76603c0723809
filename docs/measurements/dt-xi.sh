#!/bin/sh
# Remakes the tables of docs/measurements/sim-accuracy.md, "ξ against dt: enduring contacts and
# one-step collisions": per restitution e and time step dt one run of N = 1000 grains at nu = 0.8
# (the default grains, seed 1, warm-up strain 5) recorded at EVERY step over a strain W, then C(l)
# and Eq. 3 (xi --estimators integral_ratio, full range, block-bootstrap error) of the total
# contact forces and of its two parts: the contacts that carried a force at the step before
# (contacts-persistent) and those that did not (contacts-new, the collisions of this step).
# Prints CSV: e,dt,strain,forces,frames,contacting_grains,sum_FF_per_frame,xi,xi_err (nan: Eq. 3 declined,
# its ratio not a positive length)
# Usage: dt-xi.sh BUILD_DIR WORK_DIR [NU] [W] [E...] > table.csv
#   (about 10 CPU-min of runs and corr for the default set, ν = 0.8 and e = 0.5, 0; the trajectories take
#   ~1.7 GB: delete WORK_DIR afterwards)
set -e
B=$(cd "${1:-build/release}" && pwd)
W=${2:-dt-xi-work}
NU=${3:-0.8}
STRAIN=${4:-2}
if [ $# -ge 4 ]; then shift 4; else set --; fi
ES=${*:-0.5 0}
SIM=$B/sim/grancorr-sim
A=$B/analyze/grancorr-analyze
mkdir -p "$W" && cd "$W"
echo "e,dt,strain,forces,frames,contacting_grains,sum_FF_per_frame,xi,xi_err"
for e in $ES; do
  for dt in 0.002 0.001 0.0005 0.00025 0.000125; do
    F=$(python3 -c "print(round($STRAIN / $dt))")
    run=nu${NU}_e${e}_dt${dt}_W${STRAIN}
    [ -f $run.h5 ] || nice -n 10 $SIM run -N 1000 --packing-fraction $NU -e $e --dt $dt --seed 1 --warmup-strain 5 \
      --record-every 1 --frames $F --float32 --elements force,contacts,observables --threads 1 -q -o $run.h5 > $run.log
    for m in contacts contacts-persistent contacts-new; do
      out=$run.$m.results.h5
      [ -f $out ] || nice -n 10 $A corr $run.h5 --frames 1: --forces $m --threads 1 -q -o $out
      nice -n 10 $A xi $out --estimators integral_ratio --json > $run.$m.xi.json
      python3 - "$e" "$dt" "$STRAIN" "$m" "$out" "$run.$m.xi.json" <<'PY'
import json, subprocess, sys
e, dt, W, m, res, xj = sys.argv[1:]
def attr(name):
    o = subprocess.run(["h5dump", "-a", "/corr/" + name, res], capture_output=True, text=True).stdout
    return float([l for l in o.splitlines() if "(0)" in l][0].split(":")[1])
x = json.load(open(xj))
r = [q for q in x["estimators"] if q["estimator"] == "integral_ratio"][0]
# Eq. 3 declines when its ratio is not a positive length (the integral of C near 0 or negative)
xi, err = (r["xi"], r["standard_error"]) if r["applicable"] else (float("nan"), float("nan"))
print(f"{e},{dt},{W},{m},{attr('frames'):.0f},{attr('mean_grains'):.2f},{attr('mean_norm'):.6g},"
      f"{xi:.4f},{err:.4f}")
PY
    done
  done
done
