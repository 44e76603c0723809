#!/bin/sh
# corr frame blocks under MPI: wall time of one large run's correlation serially and
# under mpirun with 1 and 2 ranks, one thread per rank, side by side in one invocation, and the
# ratio. The run is made once with grancorr-sim (N grains, T frames) and reused.
# Usage: scripts/bench_corr_mpi.sh [build-dir] [N=4000] [T=120] [corr options...]
#        (default build/release; corr options default to --method direct)
set -e
B=${1:-build/release}
N=${2:-4000}
T=${3:-120}
[ $# -gt 3 ] && shift 3 || set --
OPTS=${*:---method direct}
RUN=/tmp/grancorr-bench-corr-mpi-N$N-T$T.h5
A="$B/analyze/grancorr-analyze"
if [ ! -f "$RUN" ]; then
  "$B/sim/grancorr-sim" run -q -N "$N" --frames "$T" --record-every 10 --packing-fraction 0.80 -e 0.5 \
    --warmup-strain 1 --seed 1 -o "$RUN.part" && mv "$RUN.part" "$RUN"
fi
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 OMPI_MCA_plm=isolated \
  OMPI_MCA_btl_vader_single_copy_mechanism=none OMPI_MCA_btl=self,vader
MPIRUN="mpirun --allow-run-as-root --oversubscribe"
seconds() {  # wall seconds of a command, and its own seconds_total (corr --json: from the start of corr
  # to the results written, on rank 0; without MPI start-up and shut-down). date +%s.%N: GNU.
  t0=$(date +%s.%N); "$@" --json > /tmp/grancorr-bench-corr-mpi.json; t1=$(date +%s.%N)
  inner=$(sed -n 's/.*"seconds_total": \([0-9.e+-]*\).*/\1/p' /tmp/grancorr-bench-corr-mpi.json)
  awk "BEGIN { print $t1 - $t0, $inner }"
}
echo "# corr on $RUN ($N grains, $T frames), options: $OPTS --threads 1; $(nproc) cores; load: $(cut -d' ' -f1-3 /proc/loadavg)"
set -- $(seconds "$A" corr "$RUN" $OPTS --threads 1 -o /tmp/grancorr-bench-corr-serial.h5) \
  $(seconds $MPIRUN -n 1 "$A" corr "$RUN" $OPTS --threads 1 -o /tmp/grancorr-bench-corr-mpi1.h5) \
  $(seconds $MPIRUN -n 2 "$A" corr "$RUN" $OPTS --threads 1 -o /tmp/grancorr-bench-corr-mpi2.h5)
awk "BEGIN { printf \"wall (inside corr): serial %.2f s (%.2f)   mpirun -n 1 %.2f s (%.2f)   mpirun -n 2 %.2f s (%.2f)\\n\", \
  $1, $2, $3, $4, $5, $6;
  printf \"speed-up of 2 ranks, wall: %.2f over serial, %.2f over 1 rank; inside corr: %.2f, %.2f\\n\", \
  $1 / $5, $3 / $5, $2 / $6, $4 / $6 }"
h5diff /tmp/grancorr-bench-corr-serial.h5 /tmp/grancorr-bench-corr-mpi2.h5 /corr/C /corr/C > /dev/null &&
  echo "C(l) of 2 ranks identical to serial" || echo "C(l) of 2 ranks differs from serial"
