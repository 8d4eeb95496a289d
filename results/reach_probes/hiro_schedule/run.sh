#!/usr/bin/env bash
# run.sh [STEPS] [RUNS_DIR]: OSC Reach HSAC, zoo config with HIRO's manager schedule (manager_gradient_steps=-1), seeds
# 0 1 2, resuming from each run's checkpoint. Session 16 ran it as `run.sh 15000`, then `run.sh 25000` (the budget of
# results/reach), with RUNS_DIR=/work/runs/reach_hiro; the run folders here are copies of those.
STEPS=${1:-25000}
RUNS=${2:-runs/reach_hiro}
export OMP_NUM_THREADS=1 GOMP_SPINCOUNT=20000
for s in 0 1 2; do
  sb3-hier train --algo hsac --env sb3_hier/PandaReach-v0 --seed "$s" --out "$RUNS/hsac_seed$s" --timesteps "$STEPS" \
    --eval-freq 2500 --eval-episodes 10 --checkpoint --resume --threads 1 --no-progress-bar --hparam manager_gradient_steps=-1
done
