#!/usr/bin/env bash
# HDDPG against DDPG on the deceptive point-mass U-maze, same protocol as umaze_ablation.sh (3 seeds x 20k steps,
# 64x64, 10 deterministic episodes every 2.5k): does the deterministic-worker ablation of the hierarchy learn it too?
# Usage: bash benchmarks/reproduce/umaze_ddpg.sh    (RUN_ROOT=... for the checkpoints, default runs/)
set -euo pipefail
cd "$(dirname "$0")/../.."
RUN_ROOT=${RUN_ROOT:-runs}
# one torch thread per process; GOMP_SPINCOUNT keeps the idle OpenMP thread from spinning on the other core
export OMP_NUM_THREADS=1 GOMP_SPINCOUNT=20000
python benchmarks/maze.py --env sb3_hier/PointUMaze-v0 --seeds 0 1 2 --timesteps 20000 --net-arch 64 64 --jobs 2 \
  --variants hddpg ddpg --out results/maze/umaze_ddpg --checkpoint-dir "$RUN_ROOT/maze/umaze_ddpg"
git rev-parse HEAD > results/maze/umaze_ddpg/commit.txt
