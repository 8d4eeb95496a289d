#!/usr/bin/env bash
# gymnasium-robotics U-mazes (issue 11: HSAC vs flat SAC on every maze task, 3 seeds): library defaults, 64x64, 30k steps
. /work/main/.venv/bin/activate; cd /work/main
OMP_NUM_THREADS=1 GOMP_SPINCOUNT=20000 python benchmarks/maze.py --env sb3_hier/PointMaze_UMazeDense-v3 --env-kwargs '{"continuing_task": true}' \
  --variants hsac sac --seeds 0 1 2 --timesteps 30000 --eval-freq 2500 --eval-episodes 20 --net-arch 64 64 \
  --out results/maze/pointmaze_umaze_dense
