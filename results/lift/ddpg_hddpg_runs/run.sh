#!/usr/bin/env bash
# run.sh ALGO : Panda Lift seed 0, zoo config (ddpg: lr 1e-4 in the zoo entry since session 15), 100k steps, resumes
. /work/main/.venv/bin/activate; cd /work/main; export OMP_NUM_THREADS=1 GOMP_SPINCOUNT=20000
sb3-hier train --algo $1 --env sb3_hier/PandaLift-v0 --seed 0 --config /work/main/zoo_configs/$1.yml --out /work/runs/lift_dd/$1_seed0 \
  --timesteps ${STEPS:-100000} --eval-freq 5000 --eval-episodes 10 --checkpoint --resume --threads 1 --no-progress-bar >> /work/runs/lift_dd/$1.log 2>&1
