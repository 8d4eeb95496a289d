#!/usr/bin/env bash
# How often the manager trains, on the deceptive point-mass U-maze: at every worker round (the default), every 2nd
# and every 4th round (manager_kwargs train_freq), and HIRO's one update per manager transition; 3 seeds x 20k
# steps, 64x64 networks, 10 deterministic episodes every 2.5k, learning_starts 1000 (the ablation's protocol), then
# the CPU cost per env step of each schedule against SB3 SAC (run it on an otherwise idle machine).
# Usage: bash benchmarks/reproduce/umaze_manager_schedule.sh [SEED...]   (default 0 1 2; RUN_ROOT=... for the checkpoints)
set -euo pipefail
cd "$(dirname "$0")/../.."
RUN_ROOT=${RUN_ROOT:-runs}
export OMP_NUM_THREADS=1 GOMP_SPINCOUNT=20000
SEEDS=${*:-0 1 2}
# shellcheck disable=SC2086
python benchmarks/maze.py --env sb3_hier/PointUMaze-v0 --seeds $SEEDS --timesteps 20000 --net-arch 64 64 \
  --learning-starts 1000 --out results/maze/umaze_manager_schedule --checkpoint-dir "$RUN_ROOT/maze/umaze_manager_schedule" \
  --variants 'mgr-every-1=hsac:{}' \
  'mgr-every-2=hsac:{"manager_kwargs": {"train_freq": 2}}' \
  'mgr-every-4=hsac:{"manager_kwargs": {"train_freq": 4}}' \
  'mgr-hiro=hsac:{"manager_kwargs": {"gradient_steps": -1}}'
python benchmarks/maze_cost.py --env sb3_hier/PointUMaze-v0 --net-arch 64 64 --manager-train-freqs 2 4 \
  | tee results/maze/umaze_manager_schedule/cost.txt
