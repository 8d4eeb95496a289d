#!/usr/bin/env bash
# Ran as run.sh hsac / run.sh sac (one per core, --out /work/runs/medium_sparse, runs/ copied here): sparse gymnasium-robotics PointMaze_Medium, library defaults vs flat SAC, 3 seeds x 50k (issue 11:
# >= 3 seeds on every maze task; session 10 had run seed 0 only). Same protocol as results/maze/pointmaze_medium.
. /work/main/.venv/bin/activate; cd /work/main
OMP_NUM_THREADS=1 GOMP_SPINCOUNT=20000 python benchmarks/maze.py --env sb3_hier/PointMaze_Medium-v3 --variants $1 --seeds 0 1 2 \
  --timesteps 50000 --eval-freq 5000 --eval-episodes 20 --net-arch 64 64 --out results/maze/pointmaze_medium
