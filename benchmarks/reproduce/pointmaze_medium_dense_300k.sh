#!/usr/bin/env bash
# Flat SAC on PointMaze_MediumDense (continuing task) to 300k steps, 3 seeds: how many steps SAC needs to reach 90 %
# deterministic success, against HSAC's (pointmaze_medium_dense_hiro_schedule.sh). 64x64 networks, 20 episodes every
# 5k, two runs at a time; each resumes from its checkpoint (every 5k) when started again.
# Usage: bash benchmarks/reproduce/pointmaze_medium_dense_300k.sh    (RUN_ROOT=... for the checkpoints, default runs/)
set -euo pipefail
cd "$(dirname "$0")/../.."
RUN_ROOT=${RUN_ROOT:-runs}
# one torch thread per process; GOMP_SPINCOUNT keeps the idle OpenMP thread from spinning on the other core
export OMP_NUM_THREADS=1 GOMP_SPINCOUNT=20000
python benchmarks/maze.py --env sb3_hier/PointMaze_MediumDense-v3 --env-kwargs '{"continuing_task": true}' \
  --variants sac --seeds 0 1 2 --timesteps 300000 --eval-freq 5000 --eval-episodes 20 --net-arch 64 64 --jobs 2 \
  --out results/maze/pointmaze_medium_dense_300k --checkpoint-dir "$RUN_ROOT/maze/pointmaze_medium_dense_300k"
