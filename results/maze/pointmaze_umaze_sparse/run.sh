#!/usr/bin/env bash
# Sparse gymnasium-robotics PointMaze_UMaze (reward 1 at the goal, the sb3_hier id ends the episode there; random goal
# cell), HSAC library defaults vs flat SAC, 64x64, 3 seeds x 30k, 20 episodes every 2.5k (issue 11: every maze task).
# Ran as the second half of /work/runs/umaze_gr/run.sh with --out /work/runs/umaze_gr/sparse (seed 0 session 18, hsac
# seed 1 0-12.5k session 18, the rest session 19; each resumed from its checkpoint); runs/ copied here.
OMP_NUM_THREADS=1 GOMP_SPINCOUNT=20000 python benchmarks/maze.py --env sb3_hier/PointMaze_UMaze-v3 \
  --variants hsac sac --seeds 0 1 2 --timesteps 30000 --eval-freq 2500 --eval-episodes 20 --net-arch 64 64 \
  --out results/maze/pointmaze_umaze_sparse --keep-buffers
