#!/bin/sh
# Remakes the tables and figures of docs/measurements/soft-vs-rigid.md: one state (2500 discs,
# nu = 0.80, e = 0.5, frictionless, gamma_dot = 1, sigma = 1.4, Delta = 0.364) in the rigid model
# (grancorr-sim at its defaults) and in LAMMPS (soft-vs-rigid.in: Hooke k_n = 1e5, Tsuji-style
# damping), the LAMMPS dumps imported with `grancorr-analyze import lammps`; both analysed by
# `grancorr-analyze batch` (corr --method hybrid, xi, aniso, forces) and figure cl / figure pdf.
# Both: warm-up strain 5, then 200 frames, one every strain 0.25 (window strain 50).
# LAMMPS is optional: without `lmp` on the PATH the soft side is skipped with a message.
# Usage: soft-vs-rigid.sh [BUILD_DIR [WORK_DIR [IMAGE_DIR]]]
#   (~1 CPU-min of grancorr-sim, ~1.5 CPU-min of LAMMPS, ~2 CPU-min of analyses; shared host: nice)
set -e
HERE=$(cd "$(dirname "$0")" && pwd)
B=$(cd "${1:-build/release}" && pwd)
W=${2:-soft-vs-rigid-work}
IMG=${3:-$W}
SIM=$B/sim/grancorr-sim
A=$B/analyze/grancorr-analyze
mkdir -p "$W" "$IMG"
IMG=$(cd "$IMG" && pwd)
cd "$W"

# Rigid: grancorr-sim defaults (dt = 1e-3 here), a frame every 250 steps.
[ -f rigid.h5 ] || nice -n 10 $SIM run --threads 1 --warmup-strain 5 --record-every 250 --frames 200 \
  --float32 --compression 1 -q -o rigid.h5 > rigid.log
RUNS=rigid.h5

# Soft: LAMMPS, then the import.
if command -v lmp > /dev/null 2>&1; then
  if [ ! -f soft.h5 ]; then
    mkdir -p lammps
    nice -n 10 lmp -in "$HERE/soft-vs-rigid.in" -var seed 4711 -var strain 50 -var dir lammps \
      -log lammps/log.lammps -screen none
    $A import lammps --atoms 'lammps/atoms.*.dump.gz' --pairs 'lammps/pairs.*.dump.gz' \
      --log lammps/log.lammps --restitution 0.5 --float32 --compression 1 --quiet -o soft.h5
  fi
  RUNS="rigid.h5 soft.h5"
else
  echo "soft-vs-rigid.sh: lmp (LAMMPS) not found: the soft-sphere side is skipped" >&2
fi

# corr (hybrid: the Ornstein-Zernike estimator needs the FFT part), xi, aniso, forces; one table.
nice -n 10 $A batch $RUNS -j 1 --corr-args "--method hybrid --threads 1" -q -o table.h5
nice -n 10 $A figure cl rigid.results.h5 $(ls soft.results.h5 2> /dev/null) \
  --title "rigid (grancorr-sim) and soft (LAMMPS)" \
  --width 720 --height 480 -o "$IMG/soft-vs-rigid-cl.png"
nice -n 10 $A figure pdf rigid.results.h5 $(ls soft.results.h5 2> /dev/null) \
  --width 900 --height 420 -o "$IMG/soft-vs-rigid-pdf.png"

# T, p, tau, tau/p, z: means over the window with block errors (20 blocks of 10 frames: strain
# 2.5 per block, longer than the correlation time of the stress, strain ~0.5); from /observables.
for r in $RUNS; do
  for d in temperature stress coordination max_overlap; do
    h5dump -y -w 0 -m %.12g -d /observables/$d/value "$r" | sed -n '/DATA {/,/}/p' | sed '1d;$d' \
      > "${r%.h5}.$d.txt"
  done
done
python3 - $RUNS <<'PY'
import math, re, sys
def block(xs, nb=20):
    n = len(xs) // nb * nb
    means = [sum(xs[i:i + n // nb]) / (n // nb) for i in range(0, n, n // nb)]
    m = sum(means) / nb
    return m, math.sqrt(sum((x - m) ** 2 for x in means) / (nb - 1) / nb)
print("run,T,T_err,p,p_err,tau,tau_err,tau_over_p,tau_over_p_err,z_observable,z_err,max_overlap_mean")
for run in sys.argv[1:]:
    s = run[:-3]
    rd = lambda d: [float(v) for v in re.findall(r"[-+]?[0-9.]+(?:[eE][-+]?[0-9]+)?", open(f"{s}.{d}.txt").read())]
    T, st, z, ov = rd("temperature"), rd("stress"), rd("coordination"), rd("max_overlap")
    p = [(st[4 * i] + st[4 * i + 3]) / 2 for i in range(len(st) // 4)]
    tau = [-st[4 * i + 1] for i in range(len(st) // 4)]
    ratio = [t / q for t, q in zip(tau, p)]
    row = [s]
    for xs in (T, p, tau, ratio, z):
        m, e = block(xs)
        row += [f"{m:.4g}", f"{e:.2g}"]
    row.append(f"{sum(ov) / len(ov):.3g}")
    print(",".join(row))
PY
echo
cat table.csv
