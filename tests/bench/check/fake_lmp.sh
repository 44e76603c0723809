#!/bin/sh
# A stand-in for LAMMPS in the test of anchor_ab.sh: writes to the -log file the lines the script
# reads, with a known answer: a timed run of 2000 steps at dt = 5e-4 (strain 1) whose loop took
# 4.0 s at 50 % CPU, so 2.0 CPU s per unit strain. An earlier run's lines come first (the script
# must read the last run's).
log=""
while [ $# -gt 0 ]; do
  case $1 in
    -log) log=$2; shift 2 ;;
    *) shift ;;
  esac
done
[ -n "$log" ] || exit 1
cat >"$log" <<'LOG'
Loop time of 9.0 on 1 procs for 4000 steps with 324 atoms
90.0% CPU use with 1 MPI tasks x 1 OpenMP threads
Loop time of 4.0 on 1 procs for 2000 steps with 324 atoms
50.0% CPU use with 1 MPI tasks x 1 OpenMP threads
ANCHOR p 123.0000 tau 33.0000 T 3.1000 strain 1 steps 2000 dt 0.0005 N 324
LOG
