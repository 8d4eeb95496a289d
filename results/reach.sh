#!/usr/bin/env bash
# The reduced Panda Reach comparison committed in results/ (see docs/experiments.md): hsac, sac, ddpg, hddpg x 3 seeds,
# 5,000 env steps each (seed paper: 10M steps x 5 seeds), OSC_POSE, horizon 100, learning_starts 1000, else Table 1.
# One process, one torch thread. Usage: bash results/reach_reduced.sh [RUNS_DIR]
set -euo pipefail
RUNS=${1:-runs/reach_reduced}
export OMP_NUM_THREADS=1
sb3-hier sweep --algos hsac sac ddpg hddpg --envs sb3_hier/PandaReach-v0 --seeds 0 1 2 --timesteps 5000 \
  --env-kwarg horizon=100 --hparam learning_starts=1000 --eval-freq 1250 --eval-episodes 5 --out "$RUNS"
sb3-hier robustness "$RUNS" --force 0 5 10 15 --episodes 5 --out results/reach
sb3-hier plot "$RUNS" --out results/reach --robustness results/reach/robustness.csv \
  --title "Panda Reach (OSC_POSE, horizon 100), 5k steps, 3 seeds"
