#!/usr/bin/env bash
# The Panda Reach comparison committed in results/reach (see docs/experiments.md): hsac, sac, ddpg, hddpg x 3 seeds,
# 10,000 env steps each (seed paper: 10M steps x 5 seeds), OSC_POSE, horizon 100, learning_starts 1000, else Table 1.
# Two training processes (--jobs 2), one torch thread each. Usage: bash results/reach.sh [RUNS_DIR]
set -euo pipefail
RUNS=${1:-runs/reach}
STEPS=${STEPS:-10000}
export OMP_NUM_THREADS=1
sb3-hier sweep --algos hsac sac ddpg hddpg --envs sb3_hier/PandaReach-v0 --seeds 0 1 2 --timesteps "$STEPS" --jobs 2 \
  --env-kwarg horizon=100 --hparam learning_starts=1000 --eval-freq 2000 --eval-episodes 10 --out "$RUNS"
sb3-hier robustness "$RUNS" --force 0 5 10 15 --episodes 10 --out results/reach
sb3-hier plot "$RUNS" --out results/reach --robustness results/reach/robustness.csv \
  --title "Panda Reach (OSC_POSE, horizon 100), $STEPS steps, 3 seeds"
