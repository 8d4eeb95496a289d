#!/usr/bin/env bash
# stop_at_100k.sh ALGO SEED: the run was started with a 120k target; stop it after its 100k evaluation + checkpoint,
# then finalize it at the 100k checkpoint (resume with --timesteps 100000: no further steps)
d=/work/runs/lift_dd/$1_seed$2
until grep -q "^100000.0," $d/evaluations.csv 2>/dev/null; do sleep 10; done
sleep 90
pkill -f -- "--out $d --timesteps 120000"
sleep 20
STEPS=100000 bash /work/runs/lift_dd/run_seed.sh $1 $2
