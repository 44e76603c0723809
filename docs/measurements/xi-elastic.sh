#!/bin/sh
# Remakes docs/measurements/xi-elastic.csv (see xi-elastic.md): eight dilute, nearly elastic runs
# (nu = 0.1, e = 0.9, N = 2500, sigma = 1.4, Delta = x sigma), then per run and time average one
# corr (direct, dl = sigma/100, lmax = 2.5 sigma, one angle bin) and Eq. 3 (midpoint rule on the
# bin centres) on C and C_pair over the contact shell l < sigma + Delta + 3 dl.
# Errors from the collision counts: bin b holds N_b = pair_count_b x frames collisions, C_b has the
# relative error 1/sqrt(N_b) (x sqrt 2 pooled: J^2 weights with a coefficient of variation ~ 1),
# propagated linearly. (A block error is not available: the recorded window, strain 0.8, is one
# block of the slow fluctuations of the force scale, tau_int ~ 400 frames.)
# Usage: xi-elastic.sh BUILD_DIR WORK_DIR > xi-elastic.csv     (~30 CPU-s of runs, ~1 CPU-min of corr)
set -e
B=$(cd "${1:-build/release}" && pwd)
W=${2:-xi-elastic-work}
SIM=$B/sim/grancorr-sim
A=$B/analyze/grancorr-analyze
DL=0.014
mkdir -p "$W" && cd "$W"
echo "delta_over_sigma,time_average,normalisation,xi_el_over_sigma,standard_error,dl_over_sigma,lmax_over_sigma,collisions"
for x in 0 0.1 0.2 0.26 0.3 0.4 0.5 0.6; do
  D=$(python3 -c "print(round($x * 1.4, 6))")
  [ -f d$x.h5 ] || nice -n 10 $SIM run -N 2500 --packing-fraction 0.1 -e 0.9 --diameter-halfwidth $D --frames 2000 \
    --record-every 2 --warmup-strain 20 --float32 --compression 1 --elements force,contacts,observables --threads 1 \
    -q -o d$x.h5 > d$x.log
  for ta in per-frame pooled; do
    out=d$x.$ta
    [ -f $out/corr_l.csv ] || nice -n 10 $A corr d$x.h5 --method direct --threads 1 --lmax 3.5 --dl $DL --ntheta 1 \
      --time-average $ta -q -o $out.results.h5 --csv $out
    F=$(h5dump -a /corr/frames $out.results.h5 | grep "(0)" | sed 's/.*: //')
    python3 - "$x" "$ta" "$DL" "$out/corr_l.csv" "$F" <<'PY'
import csv, math, sys
x, ta, dl, path, F = sys.argv[1:]
x = float(x); dl = float(dl); F = float(F); s = 1.4
k = math.sqrt(2) if ta == "pooled" else 1.0
L = s * (1 + x) + 3 * dl
rows = list(csv.DictReader(open(path)))
for col in ("C", "C_pair"):
    pts = []
    for r in rows:
        l = float(r["l"])
        if l >= L: break
        c, nb = float(r[col]), float(r["pair_count"]) * F
        if not math.isfinite(c) or nb <= 0: continue
        pts.append((l, c, k * abs(c) / math.sqrt(nb)))
    n = sum(l * c for l, c, e in pts); d = sum(c for l, c, e in pts)
    xi = n / d
    se = math.sqrt(sum(((l - xi) / d) ** 2 * e * e for l, c, e in pts))  # d xi / d C_b = (l_b - xi) / sum C
    ncol = sum(float(r["pair_count"]) * F for r in rows if float(r["l"]) < L)
    print(f"{x:g},{ta},{col},{xi / s:.4f},{se / s:.4f},{dl / s:.3f},{L / s:.3f},{ncol:.0f}")
PY
  done
done
