#!/bin/bash
# An example SLURM job: a sweep of the grid nu x e (mu = 0) on all allocated cores, one run per
# MPI rank at a time, then the batch analysis of its runs. Submit with `sbatch scripts/cluster-job.sbatch`
# from a directory on a file system that every node sees; adapt the #SBATCH lines to your site.
# Resubmitting the same script after a time-out or a cancellation continues: finished runs are
# skipped, interrupted ones resume from their checkpoints, and batch skips up-to-date results.
#SBATCH --job-name=grancorr-sweep
#SBATCH --nodes=2
#SBATCH --ntasks-per-node=16
#SBATCH --cpus-per-task=1
#SBATCH --time=24:00:00
#SBATCH --signal=B:TERM@300
#SBATCH --output=grancorr-sweep-%j.log
set -euo pipefail

# Where grancorr was installed (cmake --install build/release --prefix "$PREFIX").
PREFIX=${PREFIX:-$HOME/opt/grancorr}
export PATH="$PREFIX/bin:$PATH"
OUT=${OUT:-sweep-e-nu}

# Each rank runs its share of the grid (run i on rank i mod R), one run at a time, 1 thread each.
# Every element is recorded (batch needs per-grain forces and the contacts' pre-solve velocities);
# float32 + gzip: about 90 kB per frame at 2500 grains (measured), so about 0.35 GB per run here.
mpirun grancorr-sim sweep \
  --nu 0.60,0.64,0.68,0.72,0.74,0.76,0.78,0.80,0.82 --e 0.1,0.3,0.5,0.7,0.9 --mu 0 \
  -N 10000 --warmup-strain 10 --frames 1000 --record-every 5 --float32 --compression 4 \
  --checkpoint-every 20000 --out "$OUT" &
sweep_pid=$!
# SLURM sends SIGTERM 300 s before the time limit (--signal above) to this script; pass it on to
# mpirun, which passes it on to the ranks: each run writes its checkpoint and the sweep its
# manifest. Without this, the ranks would only get the SIGKILL at the limit and a run would
# restart from its last periodic checkpoint (--checkpoint-every) instead.
trap 'kill -TERM "$sweep_pid" 2>/dev/null' TERM
status=0
wait "$sweep_pid" || status=$?
while kill -0 "$sweep_pid" 2>/dev/null; do  # the trap interrupted `wait`: mpirun is still ending
  status=0
  wait "$sweep_pid" || status=$?
done
if [ "$status" -ne 0 ]; then
  echo "sweep incomplete (exit $status; see $OUT/sweep.json and the runs' .log files); resubmit to continue" >&2
  exit 1
fi

# One row per run: xi by every estimator, xi/xi_el, the anisotropy fit, force statistics; the
# derived nu_bc(e) and nu_c. The manifest's paths are relative to $OUT.
mpirun grancorr-analyze batch --manifest "$OUT/sweep.json" --analyses corr,xi,aniso,forces -o "$OUT/table.h5"
