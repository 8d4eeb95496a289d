#!/usr/bin/env bash
# Flat SAC on the point-mass U-maze to 50k steps (3 seeds, same protocol as umaze_ablation.sh): are SAC's steps to
# 90 % deterministic success more than twice HSAC's?
# Usage: bash benchmarks/reproduce/umaze_sac50k.sh    (RUN_ROOT=... for the checkpoints, default runs/)
set -euo pipefail
cd "$(dirname "$0")/../.."
RUN_ROOT=${RUN_ROOT:-runs}
# one torch thread per process; GOMP_SPINCOUNT keeps the idle OpenMP thread from spinning on the other core
export OMP_NUM_THREADS=1 GOMP_SPINCOUNT=20000
python benchmarks/maze.py --env sb3_hier/PointUMaze-v0 --seeds 0 1 2 --timesteps 50000 --net-arch 64 64 --jobs 2 \
  --variants sac --out results/maze/umaze_sac50k --checkpoint-dir "$RUN_ROOT/maze/umaze_sac50k"
git rev-parse HEAD > results/maze/umaze_sac50k/commit.txt
