#!/usr/bin/env bash
# First Panda Lift comparison committed in results/lift (see docs/experiments.md): hsac and sac, one seed each,
# 50,000 env steps (seed paper: 10M steps x 5 seeds; robosuite's rlkit SAC reference first passes return 300 at
# 226k-381k steps), OSC_POSE (not the paper's joint torques: see zoo_configs/torque/), horizon 500 as robosuite's
# benchmark, learning_starts 5000, else Table 1. Two processes (--jobs 2), one torch thread each.
# Usage: bash results/lift.sh [RUNS_DIR]
set -euo pipefail
RUNS=${1:-runs/lift}
STEPS=${STEPS:-50000}
export OMP_NUM_THREADS=1
sb3-hier sweep --algos hsac sac --envs sb3_hier/PandaLift-v0 --seeds 0 --timesteps "$STEPS" --jobs 2 \
  --hparam learning_starts=5000 --eval-freq 10000 --eval-episodes 5 --out "$RUNS"
sb3-hier robustness "$RUNS" --force 0 5 10 15 --episodes 5 --out results/lift
sb3-hier plot "$RUNS" --out results/lift --robustness results/lift/robustness.csv \
  --title "Panda Lift (OSC_POSE, horizon 500), $STEPS steps, 1 seed"
