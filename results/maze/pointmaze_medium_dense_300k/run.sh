#!/usr/bin/env bash
# Flat SAC on PointMaze_MediumDense to 300k steps, 3 seeds (issue 11: SAC's steps to 90 % deterministic success).
# One process per seed, one torch thread, two at a time on the 2 cores; each resumes from its checkpoint (every 5k).
# Ran as /work/runs/md300/run.sh sac SEED with --out /work/runs/md300 (seed 0: 0-30k session 16, 30k-45k session 17,
# 45k-300k session 18; seed 1: 0-15k session 17, the rest session 18; seed 2: session 18); runs/ copied here.
for seed in 0 1 2; do
  OMP_NUM_THREADS=1 GOMP_SPINCOUNT=20000 python benchmarks/maze.py --env sb3_hier/PointMaze_MediumDense-v3 \
    --env-kwargs '{"continuing_task": true}' --variants sac --seeds $seed --timesteps 300000 --eval-freq 5000 \
    --eval-episodes 20 --net-arch 64 64 --out results/maze/pointmaze_medium_dense_300k &
  [ $seed = 1 ] && wait
done
wait
