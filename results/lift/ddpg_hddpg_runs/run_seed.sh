#!/usr/bin/env bash
# run_seed.sh ALGO SEED : Panda Lift, zoo config, 100k steps, resumes from checkpoints
. /work/main/.venv/bin/activate; cd /work/main; export OMP_NUM_THREADS=1 GOMP_SPINCOUNT=20000
sb3-hier train --algo $1 --env sb3_hier/PandaLift-v0 --seed $2 --config /work/main/zoo_configs/$1.yml --out /work/runs/lift_dd/$1_seed$2 \
  --timesteps ${STEPS:-100000} --eval-freq 5000 --eval-episodes 10 --checkpoint --resume --threads 1 --no-progress-bar >> /work/runs/lift_dd/$1_seed$2.log 2>&1
