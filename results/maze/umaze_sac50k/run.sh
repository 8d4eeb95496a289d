#!/usr/bin/env bash
# flat SAC on the U-maze to 50k steps (3 seeds, §2a protocol): is SAC's steps-to-90 % more than twice HSAC's 5k-12.5k?
. /work/main/.venv/bin/activate; cd /work/main; (date; git rev-parse HEAD; git status --short) > /work/runs/umaze_sac50k/commit.txt
export OMP_NUM_THREADS=1 GOMP_SPINCOUNT=20000
python benchmarks/maze.py --env sb3_hier/PointUMaze-v0 --seeds 0 1 2 --timesteps 50000 --net-arch 64 64 --out /work/runs/umaze_sac50k \
  --variants sac >> /work/runs/umaze_sac50k/log 2>&1
