#!/usr/bin/env bash
# Point-mass U-maze with a manager batch of 32 and of 16 against the default 128: a smaller batch has fewer
# transitions to relabel per manager update (cheaper steps, see benchmarks/maze_cost.py); does it still learn?
# 3 seeds x 20k steps, same protocol as umaze_ablation.sh.
# Usage: bash benchmarks/reproduce/umaze_manager_batch.sh    (RUN_ROOT=... for the checkpoints, default runs/)
set -euo pipefail
cd "$(dirname "$0")/../.."
RUN_ROOT=${RUN_ROOT:-runs}
# one torch thread per process; GOMP_SPINCOUNT keeps the idle OpenMP thread from spinning on the other core
export OMP_NUM_THREADS=1 GOMP_SPINCOUNT=20000
python benchmarks/maze.py --env sb3_hier/PointUMaze-v0 --seeds 0 1 2 --timesteps 20000 --net-arch 64 64 --jobs 2 \
  --out results/maze/umaze_manager_batch --checkpoint-dir "$RUN_ROOT/maze/umaze_manager_batch" --variants \
  'manager-batch-32=hsac:{"manager_kwargs": {"batch_size": 32}}' \
  'manager-batch-16=hsac:{"manager_kwargs": {"batch_size": 16}}'
git rev-parse HEAD > results/maze/umaze_manager_batch/commit.txt
