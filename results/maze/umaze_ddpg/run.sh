#!/usr/bin/env bash
# HDDPG vs DDPG on the deceptive U-maze, 3 seeds x 20k, same protocol as results/maze/umaze (issue 11 "where cheap")
pgrep -f "out /work/runs/umaze_ddpg" >/dev/null && exit 0   # already running (session 14 started it early)

. /work/main/.venv/bin/activate; cd /work/main; (date; git rev-parse HEAD; git status --short) > /work/runs/umaze_ddpg/commit.txt
export OMP_NUM_THREADS=1 GOMP_SPINCOUNT=20000
python benchmarks/maze.py --env sb3_hier/PointUMaze-v0 --seeds 0 1 2 --timesteps 20000 --net-arch 64 64 --out /work/runs/umaze_ddpg \
  --variants hddpg ddpg >> /work/runs/umaze_ddpg/log 2>&1
